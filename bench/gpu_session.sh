#!/usr/bin/env bash
# One GPU session's measurements, results under $OUT (run from the repository root on the GPU
# machine, after Warp and the project are installed: see ../shared/gpu/README.md).
#
#   WHAT="tests ab check" BASELINE=.gpu/base BASELINE_COMMIT=39c024c bash bench/gpu_session.sh
#
#   tests   the tests that take a device, on CUDA (MPI ones too where .gpu/mpi holds the mpi4py and
#           mpich wheels for the machine's Python: pip download mpi4py mpich)
#   ab      bench.ab: this tree against $BASELINE (an earlier warpsph installed with pip --target), at
#           $AB_SIZE particles (default 1e6)
#   check   bench/gpu_check.py: final states for python -m bench.compare_devices on the CPU
#   bench   warpsph bench at $SIZES3 of $VARIANTS, $STEPS steps (default 50)
#   solids  warpsph bench --solids 80, and the cylinder-array, sphere-array and disc-pack studies on CUDA
#   motion  the cavity study at $CAVITY across (default 100) and the taylor-couette study, on CUDA
#   capillary  $CAPILLARY_STUDY (default capillary-waves) on CUDA (with $CAPILLARY_SET, e.g. "--set frames=24"): its
#           gravity numbers in parallel, each stopped after $LIMIT s (default 450), rows carried in under
#           .gpu/capillary/ read back and rows made returned under $OUT/capillary/; once all are there the
#           study over them for the JSON
#   viscosity  the layered-channels and rayleigh-taylor studies (tension at $TENSION_AT, default 32,64 per
#           wavelength) and warpsph bench of the two-phase slab with one viscosity and with two, on CUDA
#   rerun   the studies of $RERUN (default: the GPU ones of the docs with a code record) on CUDA, in parallel
#   slip    the slip-cylinders study on CUDA
#   regularise  warpsph bench of the regularisation terms against continuity+graph at 1e6 in 3D
#   tg3d    the 3D Taylor-Green study (Re = 1600, at $TG3D: default 64,128) on CUDA, its runs kept in
#           $WORK (default /tmp/work): a call stopped by its limit ($LIMIT s, SIGTERM) is continued by the
#           next from the checkpoints there, while the machine is held
#   ensemble  warpsph bench --ensemble: 256 thermal boxes of 4,096 and 64 2D wall drops against one system each
#   charts  the accuracy-against-speed studies on CUDA: Poiseuille, the 2D drop, the 2D Taylor-Green vortex
#   cells   the list-free search against the lists at 1e6 and 1e7 (3D box; noise and two phases)
#   huge    the list-free search alone in its process at $HUGE particles (default 2e8), the box made on
#           the GPU: its time per step and peak memory
#   kernels bench.kernel_times: each kernel's time per step of continuity+graph, cells+continuity+graph
#           and tg+shifting+continuity+graph (a build every fourth step; or $KERNELS) at 1e6 over 200 steps,
#           list builds included: where a build's time goes; with $BASELINE set, the baseline's too
#   experiments  warpsph bench at $SIZES3 of $VARIANTS ($STEPS steps) for each tree under $EXPERIMENTS
#           (default /tmp/experiments): a directory per tree, warpsph installed there with pip --target
#           from this commit with one of bench/experiments/*.patch applied, its label in LABEL
#   profile Nsight Compute on one launch of $PROFILE_KERNEL (a kernel name's start; default force) of
#           $PROFILE_VARIANTS (default continuity+graph cells+continuity+graph) at 1e6, the first
#           $PROFILE_SKIP (default 3) skipped: issue slots, IPC, occupancy, DRAM and L1 throughput
#           against the GPU's peaks, and the warps' stall reasons (CSV)
set -u
export PYTHONUNBUFFERED=1
py="python3 -P"
WHAT=${WHAT:-"tests ab check"}
if [ -d .gpu/mpi ] && ls .gpu/mpi/*.whl >/dev/null 2>&1; then
  python3 -m pip install -q --no-deps --prefix /tmp/mpi .gpu/mpi/*.whl
  export PATH=/tmp/mpi/bin:$PATH LD_LIBRARY_PATH=/tmp/mpi/lib:${LD_LIBRARY_PATH:-}
  export PYTHONPATH=$PYTHONPATH:$(ls -d /tmp/mpi/lib/python3*/site-packages)
fi
export PYTHONPATH=$PYTHONPATH:$PWD  # bench/ from here; warpsph from the install before it
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee $OUT/gpu.txt
for step in $WHAT; do
  case $step in
    tests)
      $py -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -15 | tee $OUT/pytest_cuda.txt ;;
    ab)
      $py -m bench.ab --baseline ${BASELINE:-.gpu/base} --baseline-commit ${BASELINE_COMMIT:-unknown} \
          --variants ${VARIANTS:-continuity+graph,reorder+graph,noise+graph,noise+two-phase+graph} \
          --size ${AB_SIZE:-1e6} --repeats ${REPEATS:-3} --out $OUT/ab.json 2>&1 | tee $OUT/ab.txt ;;
    check)
      $py bench/gpu_check.py $OUT 2>&1 | tail -3 ;;
    capillary)
      # $CAPILLARY_STUDY (default capillary-waves) at each gravity number of $GRAVITY_NUMBERS (default
      # $GRAVITY_ALL, default "0 0.5 -0.5") in parallel, each stopped after $LIMIT s, the first started
      # $SLAB_S s ahead to run the slab that the others read back. Rows carried in under
      # .gpu/capillary/$study are read back; rows made come back under $OUT/capillary/$study; once every
      # row of $GRAVITY_ALL is there, the study over all of them writes its JSON.
      study=${CAPILLARY_STUDY:-capillary-waves}
      all=${GRAVITY_ALL:-0 0.5 -0.5}
      work=/tmp/capillary_work/$study.cuda
      mkdir -p $work $OUT/capillary/$study
      cp .gpu/capillary/$study/G_*.json $work/ 2>/dev/null
      lead=yes
      for G in ${GRAVITY_NUMBERS:-$all}; do
        [ -f $work/G_$G.json ] && continue
        mkdir -p /tmp/capillary_work_$G/$study.cuda
        cp -r $work/slab* /tmp/capillary_work_$G/$study.cuda/ 2>/dev/null
        timeout -s TERM ${LIMIT:-450} $py -m warpsph.cli validate $study --device cuda --out /tmp/capillary_$G \
            --work /tmp/capillary_work_$G --set gravity_numbers=$G ${CAPILLARY_SET:-} > $OUT/capillary_$G.txt 2>&1 &
        if [ $lead = yes ]; then
          lead=no; sleep ${SLAB_S:-60}; cp -r /tmp/capillary_work_$G/$study.cuda/slab* $work/ 2>/dev/null
        fi
      done
      wait
      for G in $all; do cp /tmp/capillary_work_$G/$study.cuda/G_$G.json $work/ 2>/dev/null; done
      cp $work/G_*.json $OUT/capillary/$study/ 2>/dev/null
      missing=0; for G in $all; do [ -f $work/G_$G.json ] || missing=1; done
      if [ $missing = 0 ]; then
        $py -m warpsph.cli validate $study --device cuda --out $OUT --work /tmp/capillary_work ${CAPILLARY_SET:-} \
            2>&1 | tail -8 | tee $OUT/capillary.txt
      fi ;;
    solids)
      $py -m warpsph.cli bench --solids 80 --device cuda --steps 200 --out $OUT/solids_speed.json 2>&1 | tail -3 \
          | tee $OUT/solids.txt
      for study in cylinder-array sphere-array disc-pack; do
        $py -m warpsph.cli validate $study --device cuda --out $OUT 2>&1 | grep -v "^Module" | tee -a $OUT/solids.txt
      done ;;
    motion)
      timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate cavity --device cuda --set resolutions=${CAVITY:-100} \
          --out $OUT 2>&1 | grep -v "^Module" | tee $OUT/motion.txt
      timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate taylor-couette --device cuda --out $OUT 2>&1 \
          | grep -v "^Module" | tee -a $OUT/motion.txt ;;
    viscosity)  # in parallel, each study's log under $OUT
      timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate layered-channels --device cuda --work ${WORK:-/tmp/work} \
          --out $OUT > $OUT/layered-channels.txt 2>&1 &
      timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate rayleigh-taylor --device cuda --work ${WORK:-/tmp/work} \
          --set tension_at=${TENSION_AT:-32,64} --out $OUT > $OUT/rayleigh-taylor.txt 2>&1 &
      $py -m warpsph.cli bench --device cuda --sizes ${AB_SIZE:-1e6} --steps 100 --variants \
          noise+two-phase+graph,noise+two-phase+viscosities+graph,noise+two-phase+graph,noise+two-phase+viscosities+graph \
          --out $OUT/viscosities_speed.json > $OUT/viscosities_speed.txt 2>&1
      wait ;;
    rerun)  # the stored GPU studies of $RERUN, in parallel, each study's log under $OUT
      for study in ${RERUN:-cavity taylor-couette disc-pack kirkwood-buff-3d surface-tension-temperature \
                   layered-channels rayleigh-taylor}; do
        case $study in
          cavity) extra="--set resolutions=${CAVITY:-100}" ;;
          surface-tension-temperature) extra="--set warm_up=10000" ;;
          layered-channels) extra="--set resolutions=20,40,80 --set ratios=1,10,100" ;;
          *) extra="" ;;
        esac
        timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate $study --device cuda --work ${WORK:-/tmp/work} $extra \
            --out $OUT > $OUT/$study.txt 2>&1 &
      done
      wait ;;
    slip)
      $py -m warpsph.cli validate slip-cylinders --device cuda --out $OUT 2>&1 | grep -v "^Module" | tee $OUT/slip.txt ;;
    ensemble)
      $py -m warpsph.cli bench --ensemble thermal_box --members 256 --device cuda --steps 100 \
          --out $OUT/ensemble_thermal_box.json 2>&1 | tail -1 | tee $OUT/ensemble.txt
      $py -m warpsph.cli bench --ensemble wall_drop --members 64 --device cuda --steps 100 \
          --out $OUT/ensemble_wall_drop.json 2>&1 | tail -1 | tee -a $OUT/ensemble.txt ;;
    charts)
      for study in ${CHARTS:-poiseuille-accuracy-speed drop-accuracy-speed taylor-green-2d}; do
        timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate $study --device cuda --work ${WORK:-/tmp/work} \
            --out $OUT 2>&1 | grep -v "^Module" | tee -a $OUT/charts.txt
      done ;;
    cells)
      { echo "# warpsph ${WARPSPH_COMMIT:-unknown}, $(date -u +%FT%TZ)"
        $py -m warpsph.cli bench --device cuda --dim 3 --sizes 1e6,1e7 --steps 100 --variants \
          continuity+graph,cells+continuity+graph,noise+two-phase+graph,cells+noise+two-phase+graph \
          --out $OUT/cells.json 2>&1
      } | tee $OUT/cells.txt ;;
    huge)
      { echo "# warpsph ${WARPSPH_COMMIT:-unknown}, $(date -u +%FT%TZ)"
        $py -m warpsph.cli bench --device cuda --dim 3 --sizes ${HUGE:-2e8} --steps 20 --variants cells+continuity+graph \
          --on-device --out $OUT/huge.json 2>&1
      } | tee $OUT/huge.txt ;;
    kernels)
      for variant in ${KERNELS:-continuity+graph cells+continuity+graph tg+shifting+continuity+graph}; do
        { echo "# warpsph ${WARPSPH_COMMIT:-unknown}, $(date -u +%FT%TZ)"
          $py -m bench.kernel_times $variant --size 1e6 --steps 200 2>&1
          if [ -n "${BASELINE:-}" ]; then  # the same with the baseline first on the path
            echo "# warpsph ${BASELINE_COMMIT:-unknown} (baseline), $(date -u +%FT%TZ)"
            PYTHONPATH=$(realpath $BASELINE):$PYTHONPATH $py -m bench.kernel_times $variant --size 1e6 --steps 200 2>&1
          fi
        } | tee -a $OUT/kernel_times.txt
      done ;;
    profile)
      kernel=${PROFILE_KERNEL:-force}
      for variant in ${PROFILE_VARIANTS:-continuity+graph cells+continuity+graph}; do
        ncu --kernel-name regex:"^$kernel" --launch-skip ${PROFILE_SKIP:-3} --launch-count 1 --csv --page raw \
            --section SpeedOfLight --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis \
            --section Occupancy --section LaunchStats --section InstructionStats --section WarpStateStats \
            $py -m bench.kernel_times $variant --size 1e6 --steps 5 > $OUT/ncu_${kernel}_${variant//+/_}.csv \
            2> $OUT/ncu_${variant//+/_}.err  # no '+' in the names of files that come back
        tail -2 $OUT/ncu_${variant//+/_}.err
      done ;;
    tg3d)
      timeout -s TERM ${LIMIT:-540} $py -m warpsph.cli validate taylor-green-3d --device cuda --set resolutions=${TG3D:-64,128} \
          --work ${WORK:-/tmp/work} --out $OUT 2>&1 | grep -v "^Module" | tee $OUT/tg3d.txt ;;
    regularise)
      { echo "# warpsph ${WARPSPH_COMMIT:-unknown}, $(date -u +%FT%TZ)"
        $py -m warpsph.cli bench --device cuda --dim 3 --sizes 1e6 --steps 100 --variants \
          tg+continuity+graph,tg+shifting+continuity+graph,tg+transport+continuity+graph,tg+delta+continuity+graph 2>&1
      } | tee $OUT/regularise.txt ;;
    experiments)
      for tree in ${EXPERIMENTS:-/tmp/experiments}/*/; do
        label=$(cat $tree/LABEL)
        # a copy outside any git repository, so that its provenance is $WARPSPH_COMMIT, the label
        run=/tmp/experiment_trees/$(basename $tree)
        rm -rf $run && mkdir -p /tmp/experiment_trees && cp -r $tree $run && tree=$run
        { echo "# warpsph $label, $(date -u +%FT%TZ)"
          WARPSPH_COMMIT=$label PYTHONPATH=$(realpath $tree):$PYTHONPATH $py -m warpsph.cli bench --device cuda --dim 3 \
              --sizes ${SIZES3:-1e6} --steps ${STEPS:-50} --variants ${VARIANTS:-continuity+graph} \
              --out $OUT/experiment_$(basename $tree).json 2>&1
        } | tee $OUT/experiment_$(basename $tree).txt
      done ;;
    bench)
      { echo "# warpsph ${WARPSPH_COMMIT:-unknown}, $(date -u +%FT%TZ)"
        $py -m warpsph.cli bench --device cuda --dim 3 --sizes ${SIZES3:-1e5,1e6} --steps ${STEPS:-50} \
          --variants ${VARIANTS:-plain,reorder,reorder+graph,noise+graph} --out $OUT/bench3d.json 2>&1
      } | tee $OUT/bench3d.txt ;;
  esac
done

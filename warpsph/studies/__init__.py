"""Validation studies: parameter sweeps that keep their numbers as JSON and draw their charts.

    warpsph validate STUDY [--out docs/figures] [--device cpu] [--set NAME=VALUE] [--work DIR] [--chart-only]

A study is ``compute(table, device, log, **parameters)``, which fills ``table`` as it goes (so one
stopped by a time limit or a signal still keeps the rows it finished), and ``chart(tables, axes)``,
which draws from the tables of every device. ``--set`` changes one of the study's parameters (its
keyword arguments). A study's runs go through ``run_case``: in a temporary folder, or with
``--work DIR`` in ``DIR/<study>.<device>/<run>/``, where a complete run is read back instead of
run again and a stopped one (a time limit, a lost machine) continues from its checkpoint, so that a
study longer than a session or a job finishes over several. ``run_study`` writes
``OUT/<study>.<device>.json`` (temporary file, then rename) with the commit, the date, the device
model, the study's parameters and the code record (``write_json``) beside the numbers (and each
run's commit), and
``OUT/<study>.png`` from every device's file found; ``--chart-only`` redraws it (a GPU machine
without matplotlib computes, a desktop draws). Each study module (one topic)
registers its studies; ``get_study`` imports only the module of the one asked for
(warpsph.discovery), so a study's code record holds its own module and not the others'.
"""

from warpsph.studies.registry import (STUDIES, Study, all_studies, draw, get_study, json_files,  # noqa: F401
                                      keyword_parameters, provenance, read_run, register, run_case, run_name,
                                      run_study, study_parameters, study_value, write_json)

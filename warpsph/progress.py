"""What a run shows and hears while it goes: the progress line, the notice that Warp compiles
kernels, and Ctrl-C, which stops a run at the end of its chunk of steps."""

import glob
import os
import signal
import sys
import threading
import time as wallclock

import warp as wp

class Progress:
    """Step, simulated time, time elapsed and left, particle-steps per second: one line on a
    terminal. The rate is measured from the first call (the end of the first chunk of steps), so
    that compilation and graph capture before it do not enter the estimate. ``clock`` [s] is the
    wall clock (a test passes its own)."""

    def __init__(self, total_steps: int, count: int, quiet: bool, clock=wallclock.perf_counter):
        self.total, self.count, self.quiet, self.clock = total_steps, count, quiet, clock
        self.tty = sys.stderr.isatty()
        self.t0 = clock()
        self.reference = None  # (time, step) of the first call
        self.last = 0.0

    def __call__(self, step: int, t: float, force=False):
        now = self.clock()
        if self.reference is None:
            self.reference = (now, step)
            self.last = now
            return
        if self.quiet or (not force and now - self.last < (0.5 if self.tty else 10.0)):
            return
        self.last = now
        t_ref, step_ref = self.reference
        rate = max(step - step_ref, 1) / max(now - t_ref, 1e-9)
        left = (self.total - step) / rate
        line = (f"step {step}/{self.total}  t = {t:.5g} s  {rate * self.count:.3g} particle-steps/s  "
                f"{now - self.t0:.0f} s elapsed, {left:.0f} s left")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n", file=sys.stderr, flush=True)

    def done(self):
        if self.tty and not self.quiet and self.reference is not None:
            print(file=sys.stderr)


class Interrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (SIGINT) at the end of a chunk of steps, its checkpoint written and
    its file closed as a stopped run's: ``results``, the RunResults of the stopped run(s)."""

    def __init__(self, results: list):
        super().__init__(f"stopped by Ctrl-C at step {results[0].steps}")
        self.results = results


class StopRequest:
    """Notes Ctrl-C (SIGINT) while a run goes, so that it stops at the end of its chunk of steps
    (``requested``); a second Ctrl-C stops it at once (KeyboardInterrupt). Python's handler is
    back after ``restore``. Only the main thread receives signals: elsewhere it notes nothing."""

    def __init__(self):
        self.requested = False
        main = threading.current_thread() is threading.main_thread()
        self.previous = signal.signal(signal.SIGINT, self._note) if main else None

    def _note(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def restore(self):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
            self.previous = None


class CompileNotice:
    """Says once, through ``log``, that Warp is compiling kernels (the first run of a model, tens
    of seconds on a CPU), as soon as a build folder of this process appears in Warp's kernel cache;
    ``stop`` ends the watch."""

    def __init__(self, log, device):
        wp.init()  # the kernel cache's folder is known from here on
        self.log, self.device, self.done = log, device, threading.Event()
        self.pattern = os.path.join(wp.config.kernel_cache_dir, f"*_p{os.getpid()}_t*")
        threading.Thread(target=self._watch, daemon=True).start()

    def _watch(self):
        while not self.done.wait(0.25):
            if glob.glob(self.pattern):
                self.log(f"compiling Warp kernels for this model on {self.device} (once: later runs load them "
                         f"from {wp.config.kernel_cache_dir})")
                return

    def stop(self):
        self.done.set()

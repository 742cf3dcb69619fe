"""Ctrl-C during the native excitation design stops it promptly with KeyboardInterrupt.

The design runs in native code without the GIL; Python's signal handlers only run when the
interpreter gets control back, which the design gives it after every optimiser iteration.
"""

import os
import signal
import subprocess
import sys
import time

CHILD = r"""
import sys
from zerog import Model, _native, design_excitation
model = Model.from_urdf_string(_native.DEFAULT_ROBOT_URDF)
try:
    # A fine grid: each iteration is slower, the whole design many seconds.
    design_excitation(model, fundamental=0.5, limits="paper", grid_points=400, max_iterations=1000, verbose=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
print("finished", flush=True)
"""


def test_sigint_during_the_design_raises_keyboard_interrupt_within_seconds():
    env = dict(os.environ)
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        # Wait for the optimiser's first iterations (one line each on stderr), so the signal
        # arrives inside the native design, not during the imports.
        lines = []
        for line in child.stderr:
            lines.append(line)
            if line.startswith("excitation   2:"):
                break
        assert lines and lines[-1].startswith("excitation   2:"), "".join(lines)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        # Generous against a loaded machine: one iteration of this design is well under a
        # second of CPU, the whole design several minutes.
        out, err = child.communicate(timeout=30)
        waited = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 3, (child.returncode, out, err)
    assert out.strip() == "interrupted"
    assert "Traceback" not in err and "panicked" not in err, err
    # Stopped at the next iteration, not at the end of the design.
    # The signal may arrive before the check that follows the line already read: the
    # iterations printed are those read before it and any after.
    printed = [l for l in [*lines, *err.splitlines()] if l.startswith("excitation ")]
    last = printed[-1]
    assert int(last.split(":")[0].split()[1]) < 1000
    assert waited < 30

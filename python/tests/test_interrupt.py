"""Ctrl-C: SIGINT sent to a process in a long `run.step` raises KeyboardInterrupt promptly,
between steps, and leaves the run consistent (it goes on stepping)."""

import os
import signal
import subprocess
import sys
import textwrap
import time

from conftest import case_path

SCRIPT = textwrap.dedent(
    """
    import sys, time, tsph
    c = tsph.Case.load(sys.argv[1])
    c.set("time.end", 1e3)  # millions of steps: minutes of work
    c.set("output.interval", 1e3)
    run = tsph.Run(c)
    print("ready", flush=True)
    try:
        run.step(10**9)
        print("finished", flush=True)
    except KeyboardInterrupt:
        t0 = time.perf_counter()
        n = run.steps
        assert run.time == n * run.dt and n > 0
        assert run.probes()["t"].shape == (n + 1,)
        run.step(3)
        assert run.steps == n + 3
        print("interrupted", n, flush=True)
    """
)


def test_sigint_raises_keyboard_interrupt_promptly():
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, case_path("specimen_2d")], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        t0 = time.perf_counter()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=20)
        waited = time.perf_counter() - t0
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, out
    assert out.startswith("interrupted"), out
    assert waited < 2.0, f"KeyboardInterrupt took {waited:.2f} s"


def test_sigint_stops_tsph_run_with_its_checkpoint(tmp_path):
    script = textwrap.dedent(
        """
        import sys, json, tsph
        c = tsph.Case.load(sys.argv[1])
        c.set("time.end", 1e3)
        c.set("output.interval", 1e3)
        print("ready", flush=True)
        try:
            tsph.run(c, out=sys.argv[2])
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        """
    )
    out_dir = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-c", script, case_path("specimen_2d"), str(out_dir)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert out.strip() == "interrupted"
    import json

    s = json.loads((out_dir / "summary.json").read_text())
    assert s["complete"] is False and "interrupted by SIGINT" in s["failure"]
    assert (out_dir / "checkpoint.bin").exists()

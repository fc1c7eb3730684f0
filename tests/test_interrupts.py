"""SIGTERM and Ctrl-C wait for VTK's callbacks: raised inside one, VTK exits the program."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from app._interrupts import Terminated, held, interrupts

ROOT = Path(__file__).resolve().parents[1]

# A render whose StartEvent observer (as the frames' furniture has) receives SIGTERM.
SCRIPT = textwrap.dedent("""
    import os, signal, sys
    import pyvista as pv
    from app._interrupts import Terminated, held, interrupts
    plotter = pv.Plotter(off_screen=True, window_size=(64, 48))
    plotter.add_mesh(pv.Sphere())
    plotter.show(auto_close=False)
    def observer(*_):
        os.kill(os.getpid(), signal.SIGTERM)
        sum(range(10000))  # Python runs on inside the callback: the handler comes here
    plotter.renderer.AddObserver("StartEvent", observer)
    with interrupts():
        try:
            with {hold}:
                plotter.render()
        except Terminated:
            print("terminated after the render")
""")


def _run(hold: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkOSOpenGLRenderWindow")
    return subprocess.run([sys.executable, "-c", SCRIPT.format(hold=hold)], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.plotting
def test_sigterm_inside_a_render_callback_is_raised_when_the_render_returns():
    done = _run("held()")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "terminated after the render"


@pytest.mark.plotting
def test_unheld_vtk_exits_the_program_on_an_interrupt_in_a_callback():
    # The failure held() is there for: VTK's wrapping exits with status 1.
    done = _run("__import__('contextlib').nullcontext()")
    assert done.returncode == 1
    assert "Caught a Ctrl-C" in done.stdout + done.stderr


def test_held_signals_wait_for_the_block_and_free_ones_raise_at_once():
    finished = False
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    with interrupts():
        with pytest.raises(Terminated):
            with held():
                os.kill(os.getpid(), signal.SIGTERM)
                finished = True
        assert finished
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            signal.pthread_sigmask(signal.SIG_BLOCK, [])  # let the handler run here
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before

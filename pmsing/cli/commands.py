"""The subcommands: name → (module that defines it, one-line help).

The table lets ``pmsing`` import only the module of the command it runs (``pmsing verify`` never
loads matplotlib, meshcat, the planner or the simulator), while ``pmsing --help`` still lists every
command. Nothing here imports the library.
"""

from __future__ import annotations

COMMANDS: dict[str, tuple[str, str]] = {
    "inspect": ("inspect_command", "print M, b, J, q_a and sigma_min(J) at a task state"),
    "verify": ("verify_command", "decide whether a path is trackable (phase-plane analysis) and explain why"),
    "plan": ("plan_command", "plan a timed trajectory along a path (time-optimal, thesis eta-segments, trapezoid)"),
    "check": ("plan_command", "check a trajectory's actuator forces densely, independent of the planner's grid"),
    "simulate": ("simulate_command",
                 "simulate tracking of a trajectory on the real closed chain (constrained dynamics, model errors)"),
    "limits": ("limits_command", "find the largest payload or mass error for which a path stays robustly trackable"),
    "plot": ("plot_command", "draw actuator forces over time, the simulated (s, sdot) over the phase plane, "
                             "or the deviation over s"),
    "sweep": ("sweep_command", "run a study (many verifications or plans) on Dask, locally or on a cluster"),
    "plot-study": ("sweep_command", "draw the trackability map of a study's results"),
    "animate": ("view_command", "write a standalone HTML page animating a planned or simulated motion (works offline)"),
    "view": ("view_command", "serve the robot in meshcat on localhost and print the URL (Ctrl-C to stop)"),
    "demo": ("view_command", "verify, plan and simulate thesis path 2; write a phase-plane plot and an HTML animation"),
}


def help_for(name: str) -> str:
    return COMMANDS[name][1]

"""The friction-clip steps (statuses 16/17, ``jam_x_m``) reach the run's summary.md table and
the sweep's progress line (issue 8: a clip is a regularisation the user must see)."""

import numpy as np

from exurail.outputs.results import SUMMARY_QUANTITIES, RunResult, summary_markdown
from exurail.scenarios.sweep import _describe_sweep_case


class _Model(dict):
    name = "stub"


def test_summary_table_counts_clip_steps():
    model = _Model(speed_mps=20.0, distance_m=60.0, friction=0.4, polach=False,
                   irregularities="none", step_s=0.003, integration="newton")
    r = RunResult("new", "lut", {k: np.zeros(0) for k in (*SUMMARY_QUANTITIES, "t_s")}, "incomplete", "stopped", 1.0, 0.0,
                  jam_x_m=[10.0, 10.1, 10.2])
    text = summary_markdown([r], model)
    header = next(line for line in text.splitlines() if line.startswith("| profile"))
    row = next(line for line in text.splitlines() if line.startswith("| new | lut"))
    assert header.rstrip(" |").endswith("friction-clip steps")
    assert row.rstrip(" |").endswith("3")
    assert header.count("|") == row.count("|")


def test_sweep_progress_line_counts_clip_steps():
    c = {"params": {"speed_mps": 30.0, "scale": 2.0}, "stopped_at_m": {"lut": 36.6},
         "jam_x_m": {"lut": [1.0, 2.0], "expfit": [3.0]}}
    line = _describe_sweep_case(c)
    assert "lut stopped at 36.6 m" in line and "lut 2 friction-clip steps" in line
    assert "expfit 1 friction-clip steps" in line
    assert "friction-clip" not in _describe_sweep_case({"params": c["params"],
                                                        "stopped_at_m": {}})

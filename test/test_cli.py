# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""``boom-plan`` as a user runs it: the installed console script, its JSON and its errors.

The error paths call ``main`` in this process (what the console script runs, and the exit code it
returns): a subprocess each would only add 0.2 s of imports to every case."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from boom_planner.cli import batch_rows, main

BOOM_PLAN = shutil.which("boom-plan") or str(Path(sys.executable).parent / "boom-plan")


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([BOOM_PLAN, *args], capture_output=True, text=True, timeout=120,
                          cwd=cwd)


def run_main(args: list[str], capsys) -> tuple[int, str]:
    """``main``'s exit code and what it wrote to stderr."""
    code = main(args)
    return code, capsys.readouterr().err


def test_section6_json_has_every_field_and_reaches_the_goal():
    out = run("--config", "config/boom_46m.yaml", "--goal", "45.5", "0", "1.5", "--json",
              "--cylinders")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    for key in ("success", "joints_deg", "outlet", "position_error_m", "min_clearance_m",
                "collision_free", "plan_time_s", "iterations", "objectives", "trajectory",
                "message", "cylinders"):
        assert key in result
    assert result["success"] and result["collision_free"]
    assert result["position_error_m"] <= 1e-3
    np.testing.assert_allclose(result["outlet"], [45.5, 0.0, 1.5], atol=1e-3)
    assert result["min_clearance_m"] is None                 # no obstacles
    assert set(result["objectives"]) == {"energy", "flexibility", "tilt", "obstacle"}
    traj = result["trajectory"]
    assert len(traj["t"]) == len(traj["joints_deg"]) and traj["t"][0] == 0.0
    np.testing.assert_allclose(traj["joints_deg"][-1], result["joints_deg"], atol=1e-9)
    cylinders = result["cylinders"]
    assert np.asarray(cylinders["stroke_m"]).shape == (len(traj["t"]), 5)
    assert cylinders["total_oil_volume_l"] > 10.0               # unfolding 46 m of boom


def test_readable_line_and_plots(tmp_path):
    plot, convergence = tmp_path / "boom.png", tmp_path / "fig8.png"
    out = run("--config", "config/paper_sim.yaml", "--obstacles", "config/scenes/two_boxes.yaml",
              "--start", "0", "60", "150", "150", "162", "150", "--goal", "30", "0", "20",
              "--plot", str(plot), "--convergence", str(convergence), "--convergence-seeds", "3",
              "--cylinders")
    assert out.returncode == 0, out.stderr
    line = out.stdout.strip()
    assert line.startswith("OK") and "min clearance" in line and "mm" in line
    for png in (plot, convergence):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_batch_keeps_going_past_bad_rows(tmp_path):
    goals = tmp_path / "goals.csv"
    goals.write_text("s0,s1,s2,s3,s4,s5,gx,gy,gz\n"
                     "0,60,150,150,162,150,30,0,20\n"
                     "0,60,150,150,162,150,90,0,0\n"
                     "0,60,150,150,162,150,nan,0,0\n"
                     "0,60,150,150,abc,150,30,0,20\n"
                     "0,60,150,150,162,150,30,0\n"
                     "0,60,150,-20,162,150,30,0,20\n"
                     "0,60,150,150,162,150,25,5,15\n")
    out = run("--config", "config/paper_sim.yaml", "--batch", str(goals), "--json-lines")
    assert out.returncode == 0, out.stderr
    results = [json.loads(line) for line in out.stdout.splitlines()]
    assert [r["success"] for r in results] == [True, False, False, False, False, False, True]
    assert "beyond" in results[1]["message"]
    assert "non-finite" in results[2]["message"]
    assert "row 5" in results[3]["message"]
    assert "expected 9 values" in results[4]["message"]
    assert "outside its limits" in results[5]["message"]


def test_the_batch_header_follows_the_arm_count(tmp_path, capsys):
    """One start column per joint of the configured boom: a four-arm boom's file has five."""
    four_arms = tmp_path / "four.csv"
    four_arms.write_text("s0,s1,s2,s3,s4,gx,gy,gz\n0,60,150,150,162,30,0,20\n")
    assert [row for _, row in batch_rows(four_arms, 5)] == [
        ["0", "60", "150", "150", "162", "30", "0", "20"]]
    code, err = run_main(["--config", "config/paper_sim.yaml", "--batch", str(four_arms),
                          "--json-lines"], capsys)
    assert code == 2
    assert "must start with the header s0,s1,s2,s3,s4,s5,gx,gy,gz" in err


def _broken_config(tmp_path, key_path, value):
    document = yaml.safe_load(Path("config/paper_sim.yaml").read_text())
    section = document["/**"]["ros__parameters"]
    *parents, leaf = key_path.split(".")
    for name in parents:
        section = section[name]
    if value is None:
        del section[leaf]
    else:
        section[leaf] = value
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize("key, value, words", [
    ("boom.arm_lengths", None, "boom.arm_lengths: missing"),
    ("boom.arm_lengths", [10.0, 9.0, 9.0, 9.0],
     "boom.joint_names: expected 5 values (slew + one per arm of boom.arm_lengths), got 6"),
    ("boom.arm_lengths", [10.0, -9.0, 9.0, 9.0, 9.0], "boom.arm_lengths[1]"),
    ("boom.joint_max_deg", [270.0, 90.0, 180.0, 180.0, 200.0, ".nan"], "boom.joint_max_deg[5]"),
    ("boom.joint_min_deg", [-270.0, 95.0, 0.0, 0.0, 0.0, 0.0], "not below its maximum"),
    ("pso.particles", 0, "pso.particles"),
    ("boom.link_radius", float("inf"), "boom.link_radius: must be finite"),
])
def test_config_errors_name_the_key_and_exit_2(tmp_path, capsys, key, value, words):
    path = _broken_config(tmp_path, key, value)
    code, err = run_main(["--config", str(path), "--goal", "30", "0", "20"], capsys)
    assert code == 2
    assert words in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("args, words", [
    (["--goal", "1", "2"], "--goal"),
    (["--goal", "1", "2", "x"], "--goal"),
    (["--start", "0", "0", "0", "--goal", "30", "0", "20"], "--start needs 6 joint angles"),
    (["--batch", "missing.csv"], "cannot read missing.csv"),
    ([], "give --goal"),
    (["--goal", "30", "0", "20", "--profile", "fast"], "weights.profile"),
    (["--goal", "30", "0", "20", "--obstacles", "nope.yaml"], "nope.yaml"),
])
def test_bad_arguments_give_one_line_and_exit_2(capsys, args, words):
    code, err = run_main(args, capsys)
    assert code == 2
    assert words in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("option", ["--config", "--obstacles"])
def test_malformed_yaml_names_the_file_and_line_and_exits_2(tmp_path, capsys, option):
    # (the files are parsed with libyaml where PyYAML has it: its errors must stay as specific)
    path = tmp_path / "broken.yaml"
    path.write_text("/**:\n  ros__parameters:\n    boom: {arm_lengths: [10.0, 9.0\n")
    code, err = run_main(["--goal", "30", "0", "20", option, str(path)], capsys)
    assert code == 2
    assert f"{option}: {path} is not valid YAML" in err and "line 4" in err
    assert len(err.strip().splitlines()) == 1


def test_an_unreachable_goal_is_a_failed_goal_not_a_failed_run(capsys):
    assert main(["--config", "config/paper_sim.yaml", "--goal", "0", "0", "60", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["success"] is False and "reach" in result["message"]


def test_python_dash_m_is_the_same_command():
    out = subprocess.run([sys.executable, "-m", "boom_planner", "--goal", "30", "0", "20",
                          "--config", "config/paper_sim.yaml", "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0 and json.loads(out.stdout)["success"]

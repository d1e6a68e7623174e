"""Episodes of comotion's two-arm skills on robosuite beside bare robosuite step loops as long.

Rows (two Pandas, robosuite's 20 Hz control), one per task (TwoArmLift, TwoArmPegInHole,
TwoArmHandover): episodes of the task's skill (ILC learner) on
:class:`comotion.sim.robosuite.RobosuitePlant`, every period validated, measured and recorded
and the coupled DMP stepped, each episode as long as its placement makes it (the peg's search
and the handover's retries add periods); beside, for each of those episodes, robosuite's own
``env.reset()`` and as many ``env.step`` calls with a constant action (robosuite's default OSC,
zero deltas), the least any skill on robosuite costs. The medians over the episodes are
compared.

robosuite lives in ``.venv-robosuite`` (docs/robosuite.md): both sides run there in one child
process; without that venv the benchmark says so and gives no rows.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from _timing import row

ROOT = Path(__file__).resolve().parents[1]
PYTHON = ROOT / ".venv-robosuite" / "bin" / "python"

_CHILD = """
import json, statistics, sys, time
import numpy as np
import robosuite
from comotion.sim.robosuite import RobosuitePlant
from comotion.tasks.robosuite import SkillConfig, make_skill
repeat = int(sys.argv[1])
rows = []
for task, configuration in TASKS:
    config = SkillConfig(task, ("Panda", "Panda"), configuration, "ilc", 0)
    plant = RobosuitePlant(task, config.robots, configuration=configuration, seed=0)
    skill = make_skill(config)
    skill.run_episode(plant)  # warm-up
    ours, lengths = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        lengths.append(len(skill.run_episode(plant).t) - 1)
        ours.append(time.perf_counter() - start)
    plant.close()
    env = robosuite.make(task, robots=["Panda", "Panda"], env_configuration=configuration,
                         has_renderer=False, has_offscreen_renderer=False,
                         use_camera_obs=False, control_freq=20, ignore_done=True,
                         hard_reset=False, seed=0)
    action = np.zeros(env.action_dim)
    env.reset()
    peer = []
    for n in lengths:
        start = time.perf_counter()
        env.reset()
        for _ in range(n):
            env.step(action)
        peer.append(time.perf_counter() - start)
    env.close()
    rows.append({"task": task, "ours": statistics.median(ours), "peer": statistics.median(peer),
                 "n_steps": int(statistics.median(lengths))})
print(json.dumps(rows))
""".replace("TASKS", repr([("TwoArmLift", "parallel"), ("TwoArmPegInHole", "opposed"),
                           ("TwoArmHandover", "opposed")]))


def run(quick: bool) -> list[dict]:
    if not PYTHON.exists():
        print("  (no .venv-robosuite: make .venv-robosuite to measure robosuite's rows)")
        return []
    done = subprocess.run([str(PYTHON), "-c", _CHILD, str(3 if quick else 7)],
                          capture_output=True, text=True, check=True)
    return [row(f"{m['task']} episode, ILC skill, 2 Pandas (median {m['n_steps']} periods at "
                "20 Hz)", m["ours"], peer="bare robosuite reset + as many env.step",
                peer_seconds=m["peer"],
                notes="both in .venv-robosuite, over the same episodes' lengths; the skill "
                      "validates, measures, records and steps the coupled DMP every period")
            for m in json.loads(done.stdout.strip().splitlines()[-1])]

"""One TwoArmLift episode of comotion's skill beside a bare robosuite step loop as long.

Rows (two Pandas, robosuite's 20 Hz control):
- one episode of :class:`comotion.tasks.robosuite.LiftSkill` (ILC learner) on
  :class:`comotion.sim.robosuite.RobosuitePlant`: a new episode, reach, descend, grasp, lift
  and hold, every period validated, measured and recorded, the coupled DMP stepped; beside
  robosuite's own ``env.reset()`` and as many ``env.step`` calls with a constant action
  (robosuite's default OSC, zero deltas), the least any skill on robosuite costs.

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
sys.path.insert(0, sys.argv[1])
from _timing import median_seconds
import robosuite
from comotion.sim.robosuite import RobosuitePlant
from comotion.tasks.robosuite import LiftSkill
repeat = int(sys.argv[2])
plant = RobosuitePlant("TwoArmLift", ("Panda", "Panda"), seed=0)
skill = LiftSkill("ilc", plant.dt)
n_steps = len(skill.run_episode(plant).t) - 1
ours = median_seconds(lambda: skill.run_episode(plant), repeat=repeat)
plant.close()
env = robosuite.make("TwoArmLift", robots=["Panda", "Panda"], has_renderer=False,
                     has_offscreen_renderer=False, use_camera_obs=False, control_freq=20,
                     ignore_done=True, hard_reset=False, seed=0)
action = np.zeros(env.action_dim)
def bare():
    env.reset()
    for _ in range(n_steps):
        env.step(action)
peer = median_seconds(bare, repeat=repeat)
print(json.dumps({"ours": ours, "peer": peer, "n_steps": n_steps}))
"""


def run(quick: bool) -> list[dict]:
    if not PYTHON.exists():
        print("  (no .venv-robosuite: make .venv-robosuite to measure robosuite's rows)")
        return []
    done = subprocess.run([str(PYTHON), "-c", _CHILD, str(Path(__file__).parent),
                           str(3 if quick else 7)], capture_output=True, text=True, check=True)
    measured = json.loads(done.stdout.strip().splitlines()[-1])
    n = measured["n_steps"]
    return [row(f"TwoArmLift episode, LiftSkill ILC, 2 Pandas ({n} periods at 20 Hz)",
                measured["ours"], peer=f"bare robosuite reset + {n} env.step",
                peer_seconds=measured["peer"],
                notes="both in .venv-robosuite; the skill validates, measures, records and "
                      "steps the coupled DMP every period")]

# Diagnosis (not part of pbrlang): one repair of findobject(key) as pbrlang.synth.repair sets it up, for a saved
# DoorKey program and library. Usage: repair_one_call.py PROGRAM.pbr LIB {site|both} BUDGET_S
# "site": only the call-site worlds; "both": with findobject's own FindObject worlds (what repair_calls searches).
import sys, dataclasses, time
from pathlib import Path
from pbrlang.domains.base import make
from pbrlang.synth import curriculum as C, repair as R, driver
from pbrlang.synth.task import load_task, episode_budget
from pbrlang.lang.parser import parse
lib = Path(sys.argv[2]); mode = sys.argv[3]; budget = float(sys.argv[4])
step = load_task("tasks/minigrid/paper/doorkey.toml")
domain = make(step.env, **step.env_args)
task = C._with_library(step, lib, domain)
prog = domain.library.link(parse(Path(sys.argv[1]).read_text()))
origin = load_task("tasks/minigrid/paper/findobject.toml")
post = (("present", ("key",), True),)
class SiteOnly(R.RepairWorlds):
    def reset(self, seed):
        return super().reset(2 * seed + 1)
cls = SiteOnly if mode == "site" else R.RepairWorlds
rd = cls(make(origin.env), {"key": "goal"}, domain, prog, ("findobject", ("key",)), post, set(domain.library.procedures))
rt = dataclasses.replace(R._repair_task(origin, ("key",), ("goal",)), time_budget_s=budget)
t = time.time()
s = driver.synthesize(rt, rd, None, 0, eval_progress=R._skip_eval, workers=1)
r = s.record
print(mode, r["status"], r["search_time_s"], r.get("train_reward"), r.get("candidates"))
print(s.program_text)

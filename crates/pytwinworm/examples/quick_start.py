"""The README's quick start: the paper's fuzzy rules, one move of the fuzzy adjustable PD on
the simulated table, and its step-response figures (python-control's names).

Units: the target in rad at the worm wheel, errors in encoder counts (1 count = 6.48",
200 000 per turn), times in s, Kp in units of Kp0 = J*wn^2.

    python crates/pytwinworm/examples/quick_start.py
"""

import math

import pytwinworm as tw

paper = tw.fuzzy.paper_two_input()  # the paper's 8 rules, exact centroid
dkp = paper.evaluate(0.3, 0.6)
print(f"paper rules: dkp(0.3, 0.6) = {dkp:.15f} (631/1290 = {631 / 1290:.15f})")
assert abs(dkp - 631 / 1290) < 1e-12

# One move to 1 rad, from 1 degree before it, in the paper's 1.5 s window.
t = tw.simulate(tw.Plant(), tw.Fuzzy2(), target=1.0, duration=1.5, seed=1)
print(f"move to 1 rad: final error {t.final_error} counts, "
      f"Kp at the end {t.kp[-1] / t.controller.kp0:.2f} Kp0")
info = t.step_info()
for key in ("RiseTime", "SettlingTime", "Overshoot", "SteadyStateValue"):
    print(f"  {key:16s} {info[key]:.4g}")

# What the example shows: the fuzzy adjustable PD ends within one count of the target, the
# gain it raised to get there above Kp0, and the step figures are those of a settled move.
assert abs(t.final_error) <= 1, t.final_error
assert t.kp[-1] > t.controller.kp0
assert math.isfinite(info["SettlingTime"]) and info["SettlingTime"] < 1.5, info
print("quick start: settled within one count")

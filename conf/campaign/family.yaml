# @package _global_
# The evidence family (issue 25, docs/evidence.md): python run.py -m campaign=family
# Every member F00..F29 of the generated family (dicpp.world.family.family_member) x
# FOV 60, 85 deg x Merge 2 and the whole map: 120 jobs. Merge 2 and the whole map are
# the two sides of the thesis's question (does dividing the map pay against planning
# it whole?). Merge 1 adds nothing to the verdict: Merge 2 tries every reconnection of
# the two zone tours, depot edges included, so Merge 1's concatenations are among its
# candidates and it is never cheaper (dicpp.planning.merge; the report's claim 1). The
# TSP over the union merges no zone tours: it is one TSP over every covering point the
# zones chose, as the whole map is one TSP over its own, so it tests the zones' points,
# not the merge, and it is the costliest method (a TSP over every point).
# regime: faithful (jobs named ...-faithful): under the default auto, F29's Merge 2 at
# 60 deg would be forecast over the faithful budget and planned by the scalable regime,
# while its whole map stays faithful; the verdict compares one pipeline on both sides.
# env varies slowest and the largest members come first, so the long jobs start at
# once and the small ones fill the other worker. Timing: docs/evidence.md.
campaign:
  name: family
regime: faithful

hydra:
  sweeper:
    params:
      env: F29,F14,F00,F01,F02,F03,F04,F05,F06,F07,F08,F09,F10,F11,F12,F13,F15,F16,F17,F18,F19,F20,F21,F22,F23,F24,F25,F26,F27,F28
      merge: "'2',whole_map"
      fov: "'60','85'"

"""Exercises of 07-collapsing-elbow (the collapsing elbow measured).

Its exercise ``dual_quaternion_blend``, and the ``RETIRED`` map of the old ``dual_quaternion_skinning``,
moved to `tpskin.exercises.ch08_fixing_the_elbow` with the lecture's fixes.
"""

#: This chapter's exercises, collected by `tpskin.exercises`.
EXERCISES = ()

"""Grading seconds of the kit's notebooks (`tpskin.grading.costs`), written by
``benchmarks/bench_grading.py --measure-costs`` (one student, the solutions): do not edit.
"""

#: {notebook: seconds of its grading in a student's run, beyond the run's start}
MEASURED = {
    "00-start-here.ipynb": 2.8,
    "01-surfaces-and-off.ipynb": 8.7,
    "02-normals.ipynb": 12.6,
    "03-rotations.ipynb": 0.9,
    "04-twists.ipynb": 1.9,
    "05-skeleton-and-rigid-skinning.ipynb": 12.7,
    "06-smooth-skinning.ipynb": 6.7,
    "07-collapsing-elbow.ipynb": 2.3,
    "08-fixing-the-elbow.ipynb": 5.4,
    "09-character-animation.ipynb": 8.7,
    "10-beyond-skinning.ipynb": 3.2,
    "11-tp-animate-the-character.ipynb": 2.1,
}
#: seconds of a student's run before its first notebook (pytest's start, the staging)
START = 3.9
#: the estimate of a notebook not measured: seconds per code cell (the measured ones' mean)
SECONDS_PER_CODE_CELL = 0.298

<?xml version="1.0" encoding="utf-8"?><testsuites name="pytest tests"><testsuite name="pytest" errors="0" failures="4" skipped="0" tests="16" time="14.355" timestamp="2026-12-24T02:07:04.341668+00:00" hostname="grader"><testcase classname="stub.ipynb" name="Cell 0" time="3.427" /><testcase classname="stub.ipynb" name="Cell 1" time="0.009" /><testcase classname="stub.ipynb" name="Cell 2" time="0.016" /><testcase classname="stub.ipynb" name="Cell 3" time="0.241"><failure message="#x1B[91mNotebook cell execution failed#x1B[0m&#10;#x1B[94mCell 3: Cell outputs differ&#10;&#10;Input:&#10;#x1B[0m# NBVAL_CHECK_OUTPUT&#10;triangle_area = __import__(&quot;tpskin.checks&quot;).checks.graded_check(&quot;triangle_area&quot;, globals())&#10;&#10;#x1B[94mTraceback:#x1B[0m&#10;#x1B[94m mismatch 'stdout'#x1B[91m&#10;&#10; assert reference_output == test_output failed:&#10;&#10;  '✅ PASS trian...hecks pass.\n' == '⏳ TODO trian...meanwhile.)\n'&#10;  &#10;  - ⏳ TODO triangle_area: not done yet — 4 checks are waiting for your code.&#10;[+8 more lines; full report in element text]">#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '⏳ TODO trian...meanwhile.)\n'
  
  - ⏳ TODO triangle_area: not done yet — 4 checks are waiting for your code.
  -    stuck? hint("triangle_area") gives a first step.
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
  + ✅ PASS triangle_area — right triangle in the xy-plane: ok
  + ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
  + ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  + 🎉 triangle_area: all 4 checks pass.
#x1B[0m
</failure></testcase><testcase classname="twice.ipynb" name="Cell 0" time="3.289" /><testcase classname="twice.ipynb" name="Cell 1" time="0.025" /><testcase classname="twice.ipynb" name="Cell 2" time="0.042" /><testcase classname="twice.ipynb" name="Cell 3" time="0.278"><failure message="#x1B[91mNotebook cell execution failed#x1B[0m&#10;#x1B[94mCell 3: Cell outputs differ&#10;&#10;Input:&#10;#x1B[0m# NBVAL_CHECK_OUTPUT&#10;triangle_area = __import__(&quot;tpskin.checks&quot;).checks.graded_check(&quot;triangle_area&quot;, globals())&#10;&#10;#x1B[94mTraceback:#x1B[0m&#10;#x1B[94m mismatch 'stdout'#x1B[91m&#10;&#10; assert reference_output == test_output failed:&#10;&#10;  '✅ PASS trian...hecks pass.\n' == '❌ FAIL trian...meanwhile.)\n'&#10;  &#10;  + ✅ PASS triangle_area — right triangle in the xy-plane: ok&#10;  + ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok&#10;[+18 more lines; full report in element text]">#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '❌ FAIL trian...meanwhile.)\n'
  
  + ✅ PASS triangle_area — right triangle in the xy-plane: ok
  + ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
  - ❌ FAIL triangle_area — right triangle in the xy-plane: result: expected 0.5, got 1
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  - ❌ FAIL triangle_area — a face of the lecture's tetrahedron: result: expected 0.866025, got 1.73205
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  - ❌ FAIL triangle_area — a large triangle far from the origin: result: expected 4, got 8
  ? ^^^ ^^                                                       --------------------- ^^^
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  ? ^^^ ^^                                                        ^
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  -    triangle_area: 1 of 4 checks pass.
  ? ^^                ^^^^
  + 🎉 triangle_area: all 4 checks pass.
  ? ^                ^^^
  -    hint: np.cross(b - a, c - a) is a vector whose length is twice the area.
  -    more: hint("triangle_area", 2)
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
</failure></testcase><testcase classname="partial.ipynb" name="Cell 0" time="3.305" /><testcase classname="partial.ipynb" name="Cell 1" time="0.022" /><testcase classname="partial.ipynb" name="Cell 2" time="0.024" /><testcase classname="partial.ipynb" name="Cell 3" time="0.213"><failure message="#x1B[91mNotebook cell execution failed#x1B[0m&#10;#x1B[94mCell 3: Cell outputs differ&#10;&#10;Input:&#10;#x1B[0m# NBVAL_CHECK_OUTPUT&#10;triangle_area = __import__(&quot;tpskin.checks&quot;).checks.graded_check(&quot;triangle_area&quot;, globals())&#10;&#10;#x1B[94mTraceback:#x1B[0m&#10;#x1B[94m mismatch 'stdout'#x1B[91m&#10;&#10; assert reference_output == test_output failed:&#10;&#10;  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'&#10;  &#10;    ✅ PASS triangle_area — right triangle in the xy-plane: ok&#10;    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok&#10;[+14 more lines; full report in element text]">#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'
  
    ✅ PASS triangle_area — right triangle in the xy-plane: ok
    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
  - ❌ FAIL triangle_area — a large triangle far from the origin: result: expected 4, got 8
  ? ^^^ ^^                                                       --------------------- ^^^
  + ✅ PASS triangle_area — a large triangle far from the origin: ok
  ? ^^^ ^^                                                        ^
  -    ↳ this is twice the area: |(b − a) × (c − a)| is the area of the parallelogram; take half
  -    triangle_area: 3 of 4 checks pass.
  ? ^^                ^^^^
  + 🎉 triangle_area: all 4 checks pass.
  ? ^                ^^^
  -    hint: np.cross(b - a, c - a) is a vector whose length is twice the area.
  -    more: hint("triangle_area", 2)
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
</failure></testcase><testcase classname="tuned.ipynb" name="Cell 0" time="3.011" /><testcase classname="tuned.ipynb" name="Cell 1" time="0.019" /><testcase classname="tuned.ipynb" name="Cell 2" time="0.021" /><testcase classname="tuned.ipynb" name="Cell 3" time="0.228"><failure message="#x1B[91mNotebook cell execution failed#x1B[0m&#10;#x1B[94mCell 3: Cell outputs differ&#10;&#10;Input:&#10;#x1B[0m# NBVAL_CHECK_OUTPUT&#10;triangle_area = __import__(&quot;tpskin.checks&quot;).checks.graded_check(&quot;triangle_area&quot;, globals())&#10;&#10;#x1B[94mTraceback:#x1B[0m&#10;#x1B[94m mismatch 'stdout'#x1B[91m&#10;&#10; assert reference_output == test_output failed:&#10;&#10;  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'&#10;  &#10;    ✅ PASS triangle_area — right triangle in the xy-plane: ok&#10;    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok&#10;[+9 more lines; full report in element text]">#x1B[91mNotebook cell execution failed#x1B[0m
#x1B[94mCell 3: Cell outputs differ

Input:
#x1B[0m# NBVAL_CHECK_OUTPUT
triangle_area = __import__("tpskin.checks").checks.graded_check("triangle_area", globals())

#x1B[94mTraceback:#x1B[0m
#x1B[94m mismatch 'stdout'#x1B[91m

 assert reference_output == test_output failed:

  '✅ PASS trian...hecks pass.\n' == '✅ PASS trian...meanwhile.)\n'
  
    ✅ PASS triangle_area — right triangle in the xy-plane: ok
    ✅ PASS triangle_area — a face of the lecture's tetrahedron: ok
    ✅ PASS triangle_area — a flat (degenerate) triangle: ok
    ✅ PASS triangle_area — a large triangle far from the origin: ok
  + 🎉 triangle_area: all 4 checks pass.
  - ❌ FAIL triangle_area — unseen case 1 (a random triangle, seed 7): result: expected 0.310874, got 0.932621
  - ❌ FAIL triangle_area — unseen case 2 (a random triangle far from the origin, seed 7): result: expected 2.54212, got 7.62637
  - ❌ FAIL triangle_area — unseen case 3 (a small random triangle, seed 7): result: expected 1.09561e-06, got 3.28684e-06
  -    triangle_area: the 4 visible checks pass, but 3 of 3 cases you have not seen do not (seed 7): make sure your function computes its answer for any input.
  -    (the rest of the notebook uses tpskin's reference triangle_area meanwhile.)
#x1B[0m
</failure></testcase></testsuite></testsuites>
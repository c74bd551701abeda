"""Server start (app.warmup): the heap frozen once the default page is built."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

FREEZE = """
import gc, weakref
import app.warmup as w

class Node:
    pass

a, b = Node(), Node()
a.other, b.other = b, a  # a reference cycle: garbage only the cycle collector frees
gone = weakref.ref(a)
del a, b
before = gc.get_freeze_count()
w.freeze_heap()
print(before, gc.get_freeze_count(), gone() is None)
"""


def test_freeze_heap_collects_the_start_garbage_then_freezes_what_is_alive():
    # in a process of its own: the test process's heap stays as it is
    out = subprocess.run([sys.executable, "-c", FREEZE], cwd=ROOT, capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}).stdout.split()
    before, after, collected = int(out[0]), int(out[1]), out[2] == "True"
    assert before == 0 and after > 1_000  # what the imports made is frozen
    assert collected  # the cycle was garbage before the freeze: collected, not frozen

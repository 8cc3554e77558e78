"""The identity memo: the very same objects find their result, equal ones do not."""

from __future__ import annotations

import threading

import numpy as np

from dynsim._memo import IdentityMemo


def test_a_result_is_found_by_the_same_objects_only():
    memo = IdentityMemo(2)
    a, b = np.zeros(3), np.zeros(3)
    memo.put((a, None), "a")
    assert memo.get((a, None)) == "a"
    assert memo.get((b, None)) is None  # equal, not the same
    assert memo.get((a,)) is None  # another key length
    assert memo.lookup((b, None), lambda: "b") == "b" and memo.get((b, None)) == "b"
    assert memo.lookup((b, None), lambda: "computed again") == "b"


def test_the_oldest_result_goes_first():
    memo = IdentityMemo(2)
    keys = [(object(),) for _ in range(3)]
    for i, key in enumerate(keys):
        memo.put(key, i)
    assert [memo.get(key) for key in keys] == [None, 1, 2]


def test_each_thread_keeps_its_own_results():
    memo, key, seen = IdentityMemo(4), (object(),), []
    memo.put(key, "main")
    worker = threading.Thread(target=lambda: seen.append(memo.get(key)))
    worker.start()
    worker.join()
    assert seen == [None] and memo.get(key) == "main"

"""A batch's tasks: fixed chunks where asked for, else shrinking to single targets at the end."""

from __future__ import annotations

import math

from motionpred.framework.run.batch.driver import CHUNKS_PER_WORKER, MAX_CHUNK, task_chunks


def items(count: int) -> list:
    return [(index, [float(index), 0.0, 0.0], False) for index in range(count)]


def test_a_given_chunk_cuts_fixed_tasks() -> None:
    chunks = task_chunks(items(10), workers=2, chunk=4)
    assert [[item[0] for item in chunk] for chunk in chunks] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]


def test_default_chunks_shrink_to_single_targets() -> None:
    chunks = task_chunks(items(1000), workers=2)
    sizes = [len(chunk) for chunk in chunks]
    # the first holds ceil(1000 / 16) = 63, each later one the targets left over 16, the last ones one target
    assert sizes[0] == math.ceil(1000 / (CHUNKS_PER_WORKER * 2)) == 63
    assert sizes[1] == math.ceil((1000 - 63) / 16) == 59
    assert sizes == sorted(sizes, reverse=True) and sizes[-16:] == [1] * 16
    assert [item[0] for chunk in chunks for item in chunk] == list(range(1000))


def test_default_chunks_hold_at_most_max_chunk() -> None:
    sizes = [len(chunk) for chunk in task_chunks(items(5000), workers=1)]
    assert sizes[0] == MAX_CHUNK and sum(sizes) == 5000


def test_no_targets_no_tasks() -> None:
    assert task_chunks([], workers=2) == []

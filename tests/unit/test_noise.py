"""plants/common/noise.py: a NormalBlock gives the numbers one numpy call per draw would."""

from __future__ import annotations

import numpy as np

from plants.common.noise import NormalBlock


def test_blocks_give_the_draws_of_one_call_each_across_block_ends():
    one_by_one, blocked = np.random.default_rng(11), NormalBlock(np.random.default_rng(11), size=7)
    want, got = [], []
    for k in range(500):  # pairs and singles, so the block ends fall inside a pair too
        if k % 3:
            want += one_by_one.standard_normal(2).tolist()
            got += blocked.take(2)
        else:
            want.append(float(one_by_one.standard_normal()))
            got.append(blocked.one())
    assert got == want and len(set(got)) == len(got)


def test_a_take_longer_than_the_block_and_nothing_drawn_before_the_first():
    rng = np.random.default_rng(3)
    before = rng.bit_generator.state
    b = NormalBlock(rng, size=4)
    assert rng.bit_generator.state == before  # a sensor's earlier draws (the gyro bias) come first
    first = b.take(10)
    assert first == np.random.default_rng(3).standard_normal(10).tolist()
    assert b.take(3) == np.random.default_rng(3).standard_normal(13).tolist()[10:]

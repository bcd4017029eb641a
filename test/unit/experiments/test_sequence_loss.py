"""Loss counting from sequence numbers (panda_sim.experiments.sequence_loss)."""
import random

from hypothesis import given, strategies as st

from panda_sim.experiments.sequence_loss import SequenceCounter, count_losses


def test_contiguous_stream_loses_nothing():
    r = count_losses(("a", s) for s in range(17, 117))["a"]
    assert (r.received, r.first_seq, r.last_seq, r.lost, r.duplicates, r.reordered) == \
        (100, 17, 116, 0, 0, 0)
    assert r.numbered and r.expected == 100 and r.loss_fraction == 0.0


def test_gaps_are_counted_per_stream():
    seqs = [1, 2, 5, 6, 10]   # 3, 4, 7, 8, 9 missing
    r = count_losses([("a", s) for s in seqs] + [("b", s) for s in (1, 2, 3)])
    assert r["a"].lost == 5 and r["a"].expected == 10 and r["a"].loss_fraction == 0.5
    assert r["b"].lost == 0


def test_messages_before_the_first_are_not_lost():
    assert count_losses(("a", s) for s in (1000, 1001))["a"].lost == 0


def test_late_message_fills_its_gap_and_counts_as_reordered():
    r = count_losses(("a", s) for s in (1, 2, 4, 3, 5))["a"]
    assert r.lost == 0 and r.reordered == 1


def test_duplicates_are_not_losses():
    r = count_losses(("a", s) for s in (1, 2, 2, 3))["a"]
    assert r.lost == 0 and r.duplicates == 1 and r.received == 4


def test_unnumbered_stream_is_flagged_not_counted():
    r = count_losses(("tf", 0) for _ in range(50))["tf"]
    assert not r.numbered and r.lost == 0 and r.received == 50


def test_empty_counter():
    r = SequenceCounter().result()
    assert r.received == 0 and not r.numbered


@given(st.integers(1, 400), st.sets(st.integers(0, 399)), st.integers(0, 2 ** 20))
def test_dropping_any_subset_counts_exactly_the_dropped_inner_messages(n, drop, seed):
    sent = list(range(seed, seed + n))
    kept = [s for i, s in enumerate(sent) if i not in drop]
    if not kept:
        return
    if seed % 3 == 0:   # arrival order does not change the count
        random.Random(seed).shuffle(kept)
    r = count_losses(("a", s) for s in kept)["a"]
    inner = [s for s in sent if min(kept) <= s <= max(kept)]
    assert r.lost == len(inner) - len(kept)
    assert r.received == len(kept)

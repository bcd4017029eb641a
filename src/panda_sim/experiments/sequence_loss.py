"""Messages lost on a stream, counted from its sequence numbers.

A ROS 1 publisher numbers the messages it sends (rospy fills ``header.seq``: 1, 2, 3 ...).
A recorder that received a stream with numbers ``first .. last`` should hold
``last - first + 1`` of them; every missing number is a message lost between the publisher and
the recorder (dropped from a full queue on either side). Numbers seen twice are duplicates, a
number smaller than its predecessor is a reordering. Messages before the recorder subscribed
(below ``first``) are not losses.

Each stream is one (topic, publisher) pair: two publishers on one topic number independently.
"""
from dataclasses import dataclass
from typing import Dict, Hashable, Iterable, Tuple


@dataclass(frozen=True)
class StreamLoss:
    """Sequence figures of one stream."""

    received: int
    first_seq: int
    last_seq: int
    lost: int          # numbers in first..last never received
    duplicates: int    # messages whose number was already received
    reordered: int     # messages numbered below their predecessor
    numbered: bool     # False: every message carried the same number (the publisher sets none)

    @property
    def expected(self) -> int:
        """Messages the publisher sent from the first received to the last."""
        return self.last_seq - self.first_seq + 1 if self.received else 0

    @property
    def loss_fraction(self) -> float:
        return self.lost / self.expected if self.numbered and self.expected else 0.0


class SequenceCounter:
    """Accumulates one stream's numbers in arrival order."""

    def __init__(self):
        self.received = 0
        self._seen = set()
        self._previous = None
        self.reordered = 0

    def add(self, seq: int) -> None:
        seq = int(seq)
        self.received += 1
        if self._previous is not None and seq < self._previous:
            self.reordered += 1
        self._previous = seq
        self._seen.add(seq)

    def result(self) -> StreamLoss:
        if not self._seen:
            return StreamLoss(0, 0, 0, 0, 0, 0, False)
        first, last = min(self._seen), max(self._seen)
        if len(self._seen) == 1 and self.received > 1:
            # the same number on every message (e.g. 0): the publisher does not number them
            return StreamLoss(self.received, first, last, 0, 0, 0, False)
        return StreamLoss(self.received, first, last, lost=last - first + 1 - len(self._seen),
                          duplicates=self.received - len(self._seen), reordered=self.reordered,
                          numbered=True)


def count_losses(messages: Iterable[Tuple[Hashable, int]]) -> Dict[Hashable, StreamLoss]:
    """``{stream: StreamLoss}`` for ``(stream, seq)`` pairs in arrival order."""
    counters: Dict[Hashable, SequenceCounter] = {}
    for stream, seq in messages:
        counters.setdefault(stream, SequenceCounter()).add(seq)
    return {k: c.result() for k, c in counters.items()}

"""Messages lost in a rosbag, per topic and publisher, from their ``header.seq``.

Reads the bag raw (no deserialization): a message type whose first field is a ``Header``
starts with its ``uint32 seq``. Topics whose type has no header (``/tf``, ``/clock``,
``MarkerArray``) are counted but cannot show a loss.
"""
import struct
from dataclasses import dataclass
from typing import Dict, Optional

import rosbag

from panda_sim.experiments.sequence_loss import SequenceCounter, StreamLoss


@dataclass(frozen=True)
class TopicFigures:
    topic: str
    publisher: str
    datatype: str
    messages: int
    rate_hz: float                 # received messages per second of bag time
    loss: Optional[StreamLoss]     # None: the type has no header

    @property
    def lost(self) -> int:
        return self.loss.lost if self.loss is not None and self.loss.numbered else 0


def bag_sequences(path) -> Dict[tuple, TopicFigures]:
    """``{(topic, publisher): TopicFigures}`` of a bag file."""
    counters, counts, times, types, headed = {}, {}, {}, {}, {}
    with rosbag.Bag(str(path)) as bag:
        for topic, raw, t, conn in bag.read_messages(raw=True, return_connection_header=True):
            datatype, data, _md5, _pos, pytype = raw
            caller = conn.get("callerid", b"?")
            key = (topic, caller.decode() if isinstance(caller, bytes) else caller)
            counts[key] = counts.get(key, 0) + 1
            ts = t.to_sec()
            lo, hi = times.get(key, (ts, ts))
            times[key] = (min(lo, ts), max(hi, ts))
            types[key] = datatype
            has_header = headed.setdefault(key, bool(getattr(pytype, "_has_header", False)))
            if has_header and len(data) >= 4:
                counters.setdefault(key, SequenceCounter()).add(struct.unpack_from("<I", data)[0])
    out = {}
    for key, n in counts.items():
        lo, hi = times[key]
        rate = (n - 1) / (hi - lo) if n > 1 and hi > lo else 0.0
        loss = counters[key].result() if key in counters else None
        out[key] = TopicFigures(key[0], key[1], types[key], n, rate, loss)
    return out

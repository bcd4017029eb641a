"""panda_sim.ros.bag_sequences on bag files written here (no master needed)."""
import pytest

rosbag = pytest.importorskip("rosbag")
import genpy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from panda_sim.ros.bag_sequences import bag_sequences  # noqa: E402


def write(path, rows):
    """rows: (topic, callerid, seq or None for a header-less TFMessage, t_s). The Python writer
    keeps one connection per topic (rosbag record keeps one per publisher)."""
    with rosbag.Bag(str(path), "w") as bag:
        for topic, caller, seq, t in rows:
            if seq is None:
                msg = TFMessage()
            else:
                msg = JointState()
                msg.header.seq = seq
            bag.write(topic, msg, genpy.Time.from_sec(t),
                      connection_header={"callerid": caller, "topic": topic,
                                         "type": msg._type, "md5sum": msg._md5sum,
                                         "message_definition": msg._full_text})


def test_gaps_are_found_per_topic_and_publisher(tmp_path):
    bag = tmp_path / "b.bag"
    rows = [("/js", "/sim", s, 1 + 0.01 * s) for s in (10, 11, 12, 15, 16)]      # 13, 14 lost
    rows += [("/js2", "/other", s, 2 + 0.01 * s) for s in (1, 2, 3)]
    rows += [("/tf", "/rsp", None, 1 + 0.1 * i) for i in range(4)]
    write(bag, sorted(rows, key=lambda r: r[3]))
    figs = bag_sequences(bag)
    sim = figs[("/js", "/sim")]
    assert sim.messages == 5 and sim.lost == 2 and sim.loss.expected == 7
    assert sim.rate_hz == pytest.approx(4 / 0.06)
    assert figs[("/js2", "/other")].lost == 0
    tf = figs[("/tf", "/rsp")]
    assert tf.loss is None and tf.lost == 0 and tf.messages == 4


def test_a_contiguous_bag_loses_nothing(tmp_path):
    bag = tmp_path / "c.bag"
    write(bag, [("/js", "/sim", s, 0.001 * s) for s in range(1, 1001)])
    f = bag_sequences(bag)[("/js", "/sim")]
    assert (f.messages, f.lost, f.loss.duplicates, f.loss.first_seq, f.loss.last_seq) == \
        (1000, 0, 0, 1, 1000)

"""A thread that publishes the simulator's states, off the physics loop.

rospy's queued publishers hand every message to a writer thread per subscriber and then yield
the GIL (``time.sleep(0)`` in ``QueuedConnection.write_data``); on the physics loop that
handoff cost more than the physics itself and made the loop fall behind real time. The loop
instead takes a snapshot of each state (immutable arrays, copied status) under its lock and
puts it on a :class:`queue.SimpleQueue` (a C-level handoff with no Python lock); this thread
fills and publishes the messages in order, with the stamps the loop gave them, to
synchronous publishers (:func:`~panda_sim.ros.robot_interface.state_topic_publisher`).
Nothing is dropped while the backlog stays below ``max_backlog`` states (2 s at 1 kHz: only a
subscriber that stopped reading altogether gets there); beyond it the oldest are dropped and
counted (:attr:`StatePublisher.dropped`, in /diagnostics).
"""
import queue
import threading

import rospy


class StatePublisher:
    """Publishes snapshots with ``publish(snapshot)`` of their owner, in order, on one thread.

    :param name: thread name (for profilers).
    """

    def __init__(self, name="panda_sim_state_publisher", max_backlog=2000):
        self.max_backlog = int(max_backlog)
        self.dropped = 0
        self._queue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def put(self, owner, snapshot):
        """Queue ``owner.publish_snapshot(snapshot)``; never blocks."""
        self._queue.put((owner, snapshot))

    @property
    def backlog(self):
        """Snapshots queued and not yet published."""
        return self._queue.qsize()

    def close(self, timeout_s=1.0):
        """Publish what is queued (for at most ``timeout_s``) and stop the thread."""
        self._queue.put(None)
        self._thread.join(timeout_s)

    def _run(self):
        while True:
            item = self._queue.get()
            while item is not None and self._queue.qsize() > self.max_backlog:
                self.dropped += 1
                item = self._queue.get()
            if item is None:
                return
            owner, snapshot = item
            try:
                owner.publish_snapshot(snapshot)
            except Exception as e:  # a closed connection at shutdown, a bug: keep publishing
                if rospy.is_shutdown():
                    return
                rospy.logerr_throttle(5.0, f"panda_sim: publishing a state failed: {e!r}")

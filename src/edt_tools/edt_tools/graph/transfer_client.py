"""A client of the guidance's ``Transfer`` action in the shape of nav2_simple_commander's
``BasicNavigator``: wait for the server, send the goal, follow its feedback, get its result, cancel.

A request whose reply is lost is sent again (:mod:`edt_tools.graph.goals`); a goal the guidance
cannot fly yet (``PLANT_LOST``: no elements from the plant) or gives no result for is sent again
for ``retry_s``. After :meth:`TransferClient.server_restarting` (the guidance process is started
again) the client waits for the new server and sends the goal again for the segments that remain.
"""

import time
from collections.abc import Callable

from edt_ros.ros_common import LAW_QOS, LAW_TOPIC, TRANSFER_ACTION
from rclpy.action import ActionClient
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile

from edt_msgs.action import Transfer
from edt_msgs.msg import CurrentLaw
from edt_tools.graph import goals
from edt_tools.graph.transfer_errors import TransferError

SERVER_ENDPOINTS = (("rt", "status", True), ("rt", "feedback", True), ("rq", "send_goalRequest", False),
                    ("rr", "send_goalReply", True), ("rq", "get_resultRequest", False),
                    ("rr", "get_resultReply", True))
"""The DDS topics (prefix, suffix after ``<action>/_action/``, publisher?) of the Transfer action
server's endpoints that the client uses: its status and feedback writers, and the request readers
and reply writers of its send_goal and get_result services."""
SERVER_WAIT_S = 60.0
"""How long a restarted guidance's action server is waited for [s]."""
RETRY_PAUSE_S = 0.1
"""The pause before a goal the guidance could not fly yet is sent again [s]."""


class NoServerError(TransferError):
    """The action server did not appear, or answered none of the goal requests."""


class GoalRejectedError(TransferError):
    """The guidance rejected the goal."""


class NoResultError(TransferError):
    """No result for the goal: none within the flight's limit, or its status never ended."""


def remaining_segments(laws: list, segments: int) -> int:
    """Segments to ask for when the goal is sent again: the interrupted one and those after it."""
    active = [law for law in laws if law.active]
    if not active:
        return segments
    return max(1, int(active[-1].segment_count) - int(active[-1].segment_index))


class TransferClient:
    """The ``Transfer`` action client of ``node``; ``spin_until(predicate, limit_s) -> bool`` spins
    its executor (and does whatever the caller does while it waits). ``log.warning`` gets each goal
    sent again, ``log.info`` each goal the guidance could not fly yet; ``on_feedback(feedback)``
    each feedback. With ``follow_laws`` it keeps every ``CurrentLaw`` (:attr:`laws`)."""

    def __init__(self, node: Node, spin_until: goals.SpinUntil, log,
                 on_feedback: Callable[[Transfer.Feedback], None] | None = None,
                 follow_laws: bool = False) -> None:
        self.node = node
        self.spin_until = spin_until
        self.log = log
        self.on_feedback = on_feedback
        self.client = ActionClient(node, Transfer, TRANSFER_ACTION)
        self.action = node.resolve_topic_name(TRANSFER_ACTION)
        self.laws: list[CurrentLaw] = []
        """Every CurrentLaw received, in order."""
        if follow_laws:  # keep-all: with keep-last 1 a law could replace the one before it unread
            qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=LAW_QOS.reliability,
                             durability=LAW_QOS.durability)
            node.create_subscription(CurrentLaw, LAW_TOPIC, self.laws.append, qos)
        self.feedback: Transfer.Feedback | None = None
        """The latest feedback (sim time in ``elapsed_s``)."""
        self.handle = None
        """The goal handle of the accepted goal in flight."""
        self.goals_sent = 0
        self.accepted_at: float | None = None
        """When the first goal was accepted (``time.perf_counter``) [s]."""
        self.restarted = False
        """The server is restarting: the goal in flight is given up and sent again."""
        self.known: dict[str, set[bytes]] = {}
        """GIDs of the server endpoints seen before the restarts, per DDS topic."""
        self.laws_before = 0

    def wait_for_server(self, limit_s: float) -> None:
        if not self.spin_until(self.client.server_is_ready, limit_s):
            raise NoServerError(f"timed out after {limit_s:g} s waiting for the guidance's "
                                "Transfer action server")

    def server_restarting(self) -> None:
        """The guidance is started again: note the server endpoints in discovery now (a killed
        one's stay for its lease) and send the goal again once a new server is there."""
        for topic, gids in self._server_endpoints().items():
            self.known.setdefault(topic, set()).update(gids)
        self.restarted = True

    def send(self, goal: Transfer.Goal, limit_s: float):
        """Send ``goal`` until the server answers; its accepted goal handle, or None if the
        server restarts first. :class:`NoServerError` after ``limit_s``."""
        self.goals_sent += 1
        try:
            handle = goals.send_goal(self.client, goal, self.spin_until, limit_s, feedback=self._on_feedback,
                                     stop=self._restart_pending, on_resend=self._resent)
        except goals.NoAnswerError as err:
            raise NoServerError(f"the guidance did not answer the goal: {err}") from None
        if handle is None:
            return None
        if not handle.accepted:
            raise GoalRejectedError("guidance rejected the goal")
        if self.accepted_at is None:
            self.accepted_at = time.perf_counter()
        self.handle = handle
        self.laws_before = len(self.laws)
        return handle

    def get_result(self, limit_s: float):
        """The result response (``.status``, ``.result``) of the goal sent last, or None if the
        server restarts first; ``goals.NoAnswerError`` after ``limit_s``."""
        return goals.get_result(self.handle, self.spin_until, limit_s, stop=self._restart_pending,
                                ended=self._segments_ended)

    def cancel(self, limit_s: float = 5.0) -> None:
        """Cancel the goal in flight (the guidance publishes a zero law)."""
        if self.handle is None:
            return
        future = self.handle.cancel_goal_async()
        self.spin_until(future.done, limit_s)
        self.handle = None

    def fly(self, goal: Transfer.Goal, limit_s: float, answer_limit_s: float = 60.0,
            retry_s: float = 60.0) -> Transfer.Result:
        """The result of ``goal`` flown to its end within ``limit_s`` of wall time; each send is
        answered within ``answer_limit_s``. :class:`NoServerError`, :class:`GoalRejectedError`,
        :class:`NoResultError` otherwise."""
        segments = goal.segments
        retry_until = time.monotonic() + retry_s
        deadline = time.monotonic() + limit_s
        while True:
            if self.restarted:
                self.restarted = False
                if not self.spin_until(self._new_server, SERVER_WAIT_S):
                    raise NoServerError(f"timed out after {SERVER_WAIT_S:g} s waiting for the restarted "
                                        "guidance's Transfer action server")
                goal.segments = remaining_segments(self.laws, segments)
                retry_until = time.monotonic() + retry_s
                self.log.warning(f"goal sent again to the restarted guidance "
                                 f"({goal.segments} segment(s) left)")
            if self.send(goal, answer_limit_s) is None:
                continue
            try:
                response = self.get_result(max(0.0, deadline - time.monotonic()))
            except goals.NoAnswerError:
                raise NoResultError(f"timed out after {limit_s:.0f} s waiting for the transfer result") \
                    from None
            if response is None:
                continue
            # a status that is not terminal is no answer (a goal the server no longer knows)
            no_answer = response.status not in goals.TERMINAL
            if (no_answer or response.result.error_code == Transfer.Result.PLANT_LOST) \
                    and time.monotonic() < retry_until:
                if not no_answer:
                    self.log.info("the guidance has no elements from the plant yet: sending the goal again")
                time.sleep(RETRY_PAUSE_S)
                continue
            if no_answer:
                raise NoResultError(f"the guidance gave no result (goal status {response.status})")
            self.handle = None
            return response.result

    def _on_feedback(self, msg) -> None:
        self.feedback = msg.feedback
        if self.on_feedback is not None:
            self.on_feedback(msg.feedback)

    def _resent(self, n: int) -> None:
        self.goals_sent += 1
        self.log.warning(f"no answer to the goal after {goals.ANSWER_S:g} s; sending it again (request {n})")

    def _restart_pending(self) -> bool:
        return self.restarted

    def _segments_ended(self) -> bool:
        """An inactive law since the goal was sent: the guidance ended it."""
        return any(not law.active for law in self.laws[self.laws_before:])

    def _server_endpoints(self) -> dict[str, set[bytes]]:
        """GIDs of the action servers' endpoints this client talks to, per DDS topic."""
        out = {}
        for prefix, suffix, publisher in SERVER_ENDPOINTS:
            topic = f"{prefix}{self.action}/_action/{suffix}"
            infos = (self.node.get_publishers_info_by_topic if publisher
                     else self.node.get_subscriptions_info_by_topic)(topic, no_mangle=True)
            out[topic] = {bytes(i.endpoint_gid) for i in infos}
        return out

    def _new_server(self) -> bool:
        """Every endpoint of a server that was not there before is discovered."""
        return all(gids - self.known.get(topic, set()) for topic, gids in self._server_endpoints().items())

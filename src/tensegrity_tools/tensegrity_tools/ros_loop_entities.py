"""ROS adapter: publishers and subscriptions for the sample-rate loop, without QoS event
handlers.

rclpy gives every publisher and subscription two event handlers by default (incompatible
QoS, incompatible type), each a waitable that the Python executor adds to its wait set
and checks again at *every* wake-up. On the 100 Hz path that is most of a node's
executor time (cProfile of the controller: about 20 waitables per wake-up, for 3
subscriptions and 5 publishers). The loop topics are between our own nodes, whose QoS
is fixed in code, so their handlers are left out; the user-facing ones (``demand``,
parameters) keep rclpy's defaults and their warnings.

``bench/graph_latency.py`` measures the effect (see bench/README.md).
"""

from __future__ import annotations

from typing import Any, Callable

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

__all__ = ['loop_publisher', 'loop_subscription', 'take_queued']


def loop_publisher(node: Node, msg_type: Any, topic: str, qos: QoSProfile | int) -> Publisher:
    """``node.create_publisher`` without event handlers (see the module docstring)."""
    return node.create_publisher(
        msg_type, topic, qos, event_callbacks=PublisherEventCallbacks(use_default_callbacks=False)
    )


def loop_subscription(
    node: Node,
    msg_type: Any,
    topic: str,
    callback: Callable[[Any], None],
    qos: QoSProfile | int,
    raw: bool = False,
) -> Subscription:
    """``node.create_subscription`` without event handlers (see the module docstring)."""
    return node.create_subscription(
        msg_type,
        topic,
        callback,
        qos,
        raw=raw,
        event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False),
    )


def take_queued(subscription: Subscription) -> list[Any]:
    """The messages already queued on ``subscription`` behind the one being handled,
    oldest first, taken now (the executor then finds none of them: both of rclpy's
    executors skip an event whose take returns nothing).

    A node that falls behind the sample rate calls this in its callback, answers the older
    samples cheaply and computes only the newest: its latency stays bounded instead of
    growing with a backlog worked through sample by sample.
    """
    queued = []
    with subscription.handle:
        while True:
            taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
            if taken is None:
                return queued
            queued.append(taken[0])


def take_backlog(
    subscription: Subscription, msg: Any, behind: Callable[[Any], bool]
) -> tuple[list[Any], Any]:
    """``(superseded, to_handle)`` for ``msg``: ``([], msg)`` unless ``behind(msg)``
    (the node has fallen so far behind that it would hold ``msg`` anyway); then ``msg``
    and the messages queued behind it (:func:`take_queued`), the newest to handle, the
    older ones, oldest first, superseded.

    The queue is looked at only when ``msg`` is behind: on time, the executor hands over
    the queued messages one by one, each asked in its turn, and the sample's answer is
    not delayed by a take that finds nothing (a cold call into the middleware at every
    sample, ``bench/graph_latency.py``).

    The one rule of the controller and the force lookup, each with its own ``behind``.
    """
    if not behind(msg):
        return [], msg
    queued = take_queued(subscription)
    if not queued:
        return [], msg
    return [msg, *queued[:-1]], queued[-1]

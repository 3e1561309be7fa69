"""Proactive help: telling a human where the object he is looking for really is.

When a human looks where he falsely believes an object is (``W_BOX isLookedAtBy PATRICK`` in
*his* model, while he holds a distinct belief about ``W_BOX``), the robot understands that he is
looking for it and says where it is in its own model (section VI-A of the paper): "The object
you are looking for is next to the pink trashbin."

What is said (:func:`what_to_tell`, pure): if the robot has the object in a container, that
(``isIn``: "...is in the pink trashbin."); otherwise the parts of the robot's location the human
does not already believe (``W_BOX isOn TABLE`` is in both models, so only "next to the pink
trashbin"), or all of it if he believes more than that.

:class:`ProactiveHelper` is driven by the server's events: one subscription per human on his own
model (``?thing isLookedAtBy HUMAN``, new matches), and on :meth:`~ProactiveHelper.start` one look
at what each human already looks at. Each (human, object, robot's location) is said once: again
only when the robot's location of the object has changed. ``say`` is called on the events'
thread (and, for what is already looked at, on the thread calling ``start``), one call at a time;
if it (or reading the models) raises in an event's callback, the subscription's dispatcher logs
it (``clients.subscriptions``) and the next events still come.

The humans must be known to the robot when the helper starts: each a ``Human`` of its model,
with a model of his own.
"""

from __future__ import annotations

import functools
import logging
import threading
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Self

from clients.beliefs import BeliefSnapshot, Knowledge, Location, read_beliefs
from clients.dialogue.descriptions import Describer
from clients.dialogue.phrases import Placement, looking_for_sentence
from clients.errors import OroClientError
from clients.knowledge import MYSELF, KnowledgeClient
from clients.subscriptions import Subscription
from clients.types import Event
from contracts.enums import Trigger

__all__ = ["ProactiveHelper", "Utterance", "what_to_tell"]

_log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class Utterance:
    """Something the robot says, unasked: to whom, what, and about which object."""

    to: str
    text: str
    about: str


def what_to_tell(beliefs: BeliefSnapshot, human: str, obj: str) -> Location | None:
    """The part of the robot's location of ``obj`` to tell ``human`` looking at it; ``None``
    when he holds no distinct belief about it (he believes the robot's position, knows he does
    not know it, or the robot does not know it either)."""
    if beliefs.knowledge(human, obj) is not Knowledge.DISTINCT:
        return None
    robots = beliefs.location(obj)
    inside = frozenset(p for p in robots if p[0] == "isIn")
    if inside:
        return inside
    return (robots - beliefs.location(obj, human)) or robots


class ProactiveHelper:
    """Watches what ``humans`` look at and tells them where what they look for is.

    ::

        with ProactiveHelper(kb, ["PATRICK"], say=print):
            ...  # Utterance(to='PATRICK', text='The object you are looking for is next to
                 #           the pink trashbin.', about='W_BOX')
    """

    def __init__(
        self, kb: KnowledgeClient, humans: Iterable[str], say: Callable[[Utterance], None]
    ) -> None:
        self._kb = kb
        self._humans = tuple(dict.fromkeys(humans))
        self._say = say
        self._subscriptions: list[Subscription] = []
        self._said: dict[tuple[str, str], Location] = {}
        self._lock = threading.Lock()
        self._running = False

    @property
    def humans(self) -> tuple[str, ...]:
        return self._humans

    @property
    def active(self) -> bool:
        """Started, not stopped, and every subscription still receiving events."""
        return self._running and all(s.active for s in self._subscriptions)

    def start(self) -> Self:
        """Subscribe for every human, then help those already looking for something.

        Raises :class:`~clients.errors.UnknownAgent` for a human the robot does not know of
        (nothing is subscribed then)."""
        if self._running:
            return self
        read_beliefs(self._kb, humans=self._humans)  # every human must be known
        self._running = True
        try:
            for human in self._humans:
                self._subscriptions.append(
                    self._kb.model(human).subscribe(
                        [f"?thing isLookedAtBy {human}"],
                        functools.partial(self._on_event, human),
                        trigger=Trigger.NEW_MATCHES,
                        on_close=functools.partial(self._on_close, human),
                    )
                )
            for human in self._humans:
                looked_at = self._kb.model(human).find([f"?thing isLookedAtBy {human}"])
                self._consider(human, [str(b["thing"]) for b in looked_at])
        except OroClientError:
            self.stop()
            raise
        return self

    def stop(self) -> None:
        """Cancel the subscriptions: nothing is said once this returns. Idempotent."""
        self._running = False
        subscriptions, self._subscriptions = self._subscriptions, []
        for subscription in subscriptions:
            subscription.cancel()

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _on_event(self, human: str, event: Event) -> None:
        self._consider(human, [str(b["thing"]) for b in event.bindings if "thing" in b])

    def _on_close(self, human: str, error: OroClientError) -> None:
        _log.warning("proactive help for %s stopped: %s", human, error)

    def _consider(self, human: str, looked_at: list[str]) -> None:
        if not looked_at:
            return
        with self._lock:
            if not self._running:
                return
            beliefs = read_beliefs(self._kb, humans=[human])
            describer: Describer | None = None
            for obj in looked_at:
                if obj not in beliefs.objects:
                    continue  # not a belief-tracked object: nothing to be mistaken about
                tell = what_to_tell(beliefs, human, obj)
                robots = beliefs.location(obj)
                if tell is None or self._said.get((human, obj)) == robots:
                    continue
                describer = describer or Describer(self._kb.model(MYSELF))
                text = looking_for_sentence(
                    Placement(predicate, describer.name(landmark))
                    for predicate, landmark in sorted(tell)
                )
                utterance = Utterance(to=human, text=text, about=obj)
                _log.info("telling %s: %s", human, text)
                self._say(utterance)
                self._said[(human, obj)] = robots

"""The generic HTN engine on a toy domain: walking a line by steps and jumps."""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

import pytest

from clients.planner.htn import Domain, Subtask, Task, find_plan


class Kind(enum.StrEnum):
    STEP = "step"
    JUMP = "jump"
    LOOK = "look"


@dataclass(frozen=True)
class Move:
    kind: Kind
    by: int = 0


Alternatives = Sequence[Sequence[Subtask[int, Move]]]


def _arrived(position: int, target: int) -> Alternatives:
    return [[]] if position == target else []


def _by_step(position: int, target: int) -> Alternatives:
    return [[Move(Kind.STEP, 1), GO(target)]] if position < target else []


def _by_jump(position: int, target: int) -> Alternatives:
    return [[Move(Kind.JUMP, 2), GO(target)]] if position + 2 <= target else []


GO: Task[int, Move] = Task("go", (_arrived, _by_step, _by_jump))


def _move(position: int, move: Move) -> int | None:
    return position + move.by


def _look(position: int, move: Move) -> int | None:
    return position


COSTS = {Kind.STEP: 1.0, Kind.JUMP: 1.5, Kind.LOOK: 0.25}


def line(*, look_before_jumping: bool = False, jump: bool = True) -> Domain[int, Move]:
    def supports(position: int, move: Move) -> Sequence[Move]:
        return (Move(Kind.LOOK),) if look_before_jumping and move.kind is Kind.JUMP else ()

    operators = {Kind.STEP: _move, Kind.LOOK: _look}
    if jump:
        operators[Kind.JUMP] = _move
    return Domain("line", operators, lambda _, m: COSTS[m.kind], supports=supports)


def test_the_cheapest_decomposition_wins_over_the_first_found() -> None:
    solution = find_plan(line(), 0, [GO(4)])

    assert solution is not None
    assert [s.action.kind for s in solution.steps] == [Kind.JUMP, Kind.JUMP]
    assert solution.cost == 3.0


def test_among_equal_costs_the_methods_order_decides() -> None:
    solution = find_plan(line(), 0, [GO(3)])

    assert solution is not None
    # step-then-jump and jump-then-step both cost 2.5: the step method comes first
    assert [s.action.kind for s in solution.steps] == [Kind.STEP, Kind.JUMP]


def test_supports_come_just_before_their_action_and_are_linked_to_it() -> None:
    solution = find_plan(line(look_before_jumping=True), 0, [GO(2)])

    assert solution is not None
    # a look and a jump (1.75) beat two steps (2.0)
    assert [s.action.kind for s in solution.steps] == [Kind.LOOK, Kind.JUMP]
    assert solution.steps[1].after == (0,)
    assert solution.cost == 1.75


def test_no_decomposition_is_no_solution() -> None:
    assert find_plan(line(), 3, [GO(1)]) is None


def test_an_action_without_an_operator_is_named() -> None:
    with pytest.raises(KeyError, match="jump"):
        find_plan(line(jump=False), 0, [GO(2)])


def test_an_empty_agenda_is_an_empty_plan() -> None:
    solution = find_plan(line(), 0, [])

    assert solution is not None
    assert solution.steps == ()
    assert solution.cost == 0

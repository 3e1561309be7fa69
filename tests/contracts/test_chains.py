"""Chains of agents and their model ids (:mod:`contracts.chains`)."""

from __future__ import annotations

from urllib.parse import quote

from contracts.chains import SEPARATOR, chain_of, chain_problem, chains_up_to, model_id


def test_a_chains_id_reads_back_as_the_chain() -> None:
    for chain in [(), ("PATRICK",), ("PATRICK", "BOB"), ("A-1", "ROBOT", "b_2", "A-1")]:
        assert chain_of(model_id(chain)) == chain
    assert model_id(()) == "myself"
    assert model_id(("PATRICK", "BOB")) == "PATRICK~BOB"


def test_a_chains_id_needs_no_escaping_in_a_url() -> None:
    name = model_id(("PATRICK", "BOB", "ROBOT"))

    assert quote(name, safe="") == name
    assert SEPARATOR not in "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-."


def test_the_problems_name_what_is_wrong() -> None:
    assert chain_problem(("PATRICK", "BOB"), "ROBOT", 2) is None
    assert chain_problem(("PATRICK", "ROBOT"), "ROBOT", 2, agents={"PATRICK"}) is None
    assert "3 agents deep" in str(chain_problem(("A", "B", "A"), "ROBOT", 2))
    assert "'B' twice in a row" in str(chain_problem(("A", "B", "B"), "ROBOT", 4))
    assert "starts with the robot" in str(chain_problem(("ROBOT", "A"), "ROBOT", 4))
    assert "'NOBODY' is no agent" in str(chain_problem(("A", "NOBODY"), "R", 2, agents={"A"}))


def test_every_chain_up_to_a_depth_is_listed_once_by_depth() -> None:
    chains = list(chains_up_to(["ROBOT", "A", "B"], "ROBOT", 2))

    assert chains == [
        (),
        ("A",),
        ("B",),
        ("A", "ROBOT"),
        ("A", "B"),
        ("B", "ROBOT"),
        ("B", "A"),
    ]
    # n agents besides the robot: n chains of one, then n of every chain of d for each further
    assert len(list(chains_up_to([f"H{i}" for i in range(9)], "ROBOT", 2))) == 1 + 9 + 9 * 9
    assert all(chain_problem(c, "ROBOT", 2) is None for c in chains)

# The paper's Fig. 2: a lack of belief.
#
# (a) Patrick, Bob and the robot share the same beliefs. The black box is next to the grey box,
#     in everyone's view; Bob puts the white box behind the grey box while Patrick watches (from
#     where Patrick stands the grey box hides it, but he saw it put there).
# (b) Patrick is away; Bob moves the black box next to the pink trashbin, behind it as seen from
#     Patrick's place.
# (c) Patrick comes back. He cannot see the black box's new place (behind the trashbin), but he
#     sees that its former place, next to the grey box, is empty: he knows that he does not know
#     where it is ("B_BOX hasKnownLocation false" in his model). The white box stays behind the
#     grey box: Patrick does not see it ("W_BOX notVisibleBy PATRICK") but still knows where it
#     is; the robot sees both (section VI-A's extract of the two models). That extract also
#     has "B_BOX isVisibleBy PATRICK" in the robot's model: it cannot hold beside "B_BOX
#     hasKnownLocation false" in Patrick's (an object he sees where the robot sees it is one he
#     knows the place of); here, as in the story, the black box is hidden from him.
#
# The scene is Fig. 1's (paper-fig1.yaml has the top view and every place's coordinates), but
# for the black box, which starts at B_b (-0.15, -0.08), next to the grey box:
#   - at the start everyone sees both boxes (W_init (0.0, -0.28), B_b);
#   - every line from Patrick's eyes (-0.2, -0.75, 1.6) to W_a (-0.40, 0.26) goes through the
#     grey box, every line to W_b (0.70, 0.31) through the trashbin: hidden, in his field of
#     view; nothing stands between his eyes and B_b: in (c) he sees that place, empty;
#   - the robot sees both boxes at every step.
# The robot stands where it does in Fig. 1: in (c) it reaches the white box (W_a), not the black
# one (W_b).
# Patrick reaches the black box from where he stands: in Fig. 4(b), once informed, he picks it
# up, no walk between. No place next to the trashbin is both hidden from his eyes and within a
# person's default reach (0.75 m from the body centre): the trashbin's shadow, as seen from him,
# begins more than 1.1 m away (the nearest hidden place next to it, 1.26 m), and W_b is 1.38 m
# from him. So his reach here is 1.45 m (he leans across the table): he reaches W_b and W_a
# (1.06 m), which the robot reaches too, and the planner shares the work as the paper's plan
# does (Patrick the black box, the robot the white).
# Moving Patrick instead does not do: with the table, the grey box and the trashbin where Fig. 1
# has them (the paper's two scenes share the set-up), the places from which a hidden place next
# to the trashbin is within the default reach are behind the table (beside the robot) or at its
# east end (where Bob stands), close to the trashbin; from none of them is any place on the
# table hidden by the grey box, where the white box must stay out of his sight (Fig. 2's "W_BOX
# notVisibleBy PATRICK", the sight lines below). The lack of belief within his reach and the
# white box hidden behind the grey box exclude each other at the default reach.
# (Checked by tests/geometry/scenario/test_loader.py, sight line by sight line, and, for the
# reach, by tests/geometry/scenario/test_fig2_reach.py over every standing place on a 5 cm grid.)
name: paper-fig2
description: >-
  Lack of belief: Patrick is away while Bob moves the black box behind the pink trashbin; back,
  he sees its former place empty and knows he does not know where it is.
time_step: 1.0

entities:
  - id: TABLE
    class: Table
    shape: {box: [1.6, 0.8, 0.75]}
    pose: {position: [0.0, 0.0, 0.375]}
  - id: GREY_BOX
    class: Box
    shape: {box: [0.5, 0.5, 0.5]}
    pose: {on: TABLE, at: [-0.52, -0.12]}
    movable: false
    facts: {hasColor: grey}
  - id: PINK_TRASHBIN
    class: Trashbin
    shape: {box: [0.3, 0.3, 0.45]}
    pose: {on: TABLE, at: [0.45, 0.12]}
    movable: false
    container: open
    facts: {hasColor: pink}
  - id: W_BOX
    class: Box
    shape: {box: [0.12, 0.12, 0.12]}
    pose: {on: TABLE, at: [0.0, -0.28]}        # W_init
    movable: true
    facts: {hasColor: white}
  - id: B_BOX
    class: Box
    shape: {box: [0.12, 0.12, 0.12]}
    pose: {on: TABLE, at: [-0.15, -0.08]}      # B_b: next to the grey box, in Patrick's view
    movable: true
    facts: {hasColor: black}

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    fov_deg: 120
    reach_m: 0.85
    body: {position: [-0.25, 0.8, 0.65], yaw_deg: -90}
    head: {position: [0.0, 1.0, 1.2], look_at: [0.15, 0.0, 0.8]}
  - id: PATRICK
    class: Human
    reach_m: 1.45                              # across the table: see the header (why not 0.75)
    body: {position: [-0.2, -0.85, 0.875], yaw_deg: 90}
    head: {position: [-0.2, -0.75, 1.6], look_at: [0.2, 0.05, 0.8]}
  - id: BOB
    class: Human
    body: {position: [1.25, -0.55, 0.875], yaw_deg: 180}
    head: {position: [1.15, -0.55, 1.6], look_at: [0.0, 0.0, 0.8]}

steps:
  - name: a_all_present
    description: >-
      Fig. 2(a). Everyone sees both boxes; then Bob puts the white box behind the grey box, where
      Patrick cannot see it any more but saw it go.
    event:
      event: BOB moves W_BOX
      to: {on: TABLE, at: [-0.4, 0.26]}        # W_a

  - name: b_patrick_away
    description: Fig. 2(b). Patrick leaves; Bob moves the black box.
    events:
      - PATRICK leaves
      - event: BOB moves B_BOX
        to: {on: TABLE, at: [0.7, 0.31]}       # W_b's place: behind the trashbin from Patrick

  - name: c_patrick_back
    description: >-
      Fig. 2(c). Patrick is back where he stood: the black box's former place (B_b) is in his view
      and empty, its new place is hidden behind the trashbin: he knows he does not know.
    events:
      - PATRICK returns
      # One more frame, nothing changing: Algorithm 2 computes an agent's facts before it checks
      # whether he sees the place where he believes an object is, so what he notices on his
      # return shows in his facts from the next frame on.
      - PATRICK waits

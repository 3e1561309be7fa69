# The paper's Fig. 5: skipping a communication action.
#
# The story of Fig. 1 (paper-fig1.yaml has the top view and every place's coordinates) brings
# Patrick to a false belief: back from his absence, he believes the white box is behind the grey
# box (W_a), while the robot sees it next to the pink trashbin (W_b), hidden from Patrick by the
# trashbin. The robot and Patrick must clean the table; the plan (Fig. 6(a)) has the robot
# inform Patrick of the white box's place before his first action that involves it.
# (d) Fig. 5(a): Patrick's first action, which does not involve the white box: he takes the black
#     box and puts it down at the table's edge in front of him; he still cannot see W_b.
# (e) Fig. 5(b): Patrick walks to the table's east end and looks at the white box's new place:
#     he sees it there, his belief is updated, and the communication action is skipped: its
#     effect already holds.
#
# Sight lines (checked by tests/geometry/scenario/test_loader.py):
#   - in (c) and (d) every line from Patrick's eyes (-0.2, -0.75, 1.6) to W_b (0.70, 0.31) goes
#     through the trashbin, and every line to W_a (-0.40, 0.26) through the grey box;
#   - in (e) his eyes are at (1.05, 0.30, 1.6), 0.35 m from W_b, which nothing hides; his gaze
#     goes through its centre.
name: paper-fig5
description: >-
  Skipping communication: after Fig. 1's story and his first action, Patrick walks to the
  trashbin's side and looks at the white box's new place, which updates his belief.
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
    pose: {on: TABLE, at: [0.22, -0.16]}       # B_a: next to the pink trashbin
    movable: true
    facts: {hasColor: black}

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [0.2, 1.35, 0.65], yaw_deg: -90}
    head: {position: [0.2, 1.25, 1.2], look_at: [0.15, 0.0, 0.8]}
  - id: PATRICK
    class: Human
    body: {position: [-0.2, -0.85, 0.875], yaw_deg: 90}
    head: {position: [-0.2, -0.75, 1.6], look_at: [0.2, 0.05, 0.8]}
  - id: BOB
    class: Human
    body: {position: [1.25, -0.55, 0.875], yaw_deg: 180}
    head: {position: [1.15, -0.55, 1.6], look_at: [0.0, 0.0, 0.8]}

steps:
  - name: a_all_present
    description: >-
      Fig. 1(a) (as in paper-fig1.yaml). Everyone sees both boxes; then Bob puts the white box behind the grey box, where
      Patrick cannot see it any more but saw it go.
    event:
      event: BOB moves W_BOX
      to: {on: TABLE, at: [-0.4, 0.26]}        # W_a

  - name: b_patrick_away
    description: Fig. 1(b). Patrick leaves; Bob moves both boxes.
    events:
      - PATRICK leaves
      - event: BOB moves W_BOX
        to: {on: TABLE, at: [0.7, 0.31]}       # W_b: behind the trashbin from Patrick's place
      - event: BOB moves B_BOX
        to: {on: TABLE, at: [-0.15, -0.08]}    # B_b: next to the grey box, in Patrick's view

  - name: c_patrick_back
    description: >-
      Fig. 1(c). Patrick is back where he stood: he sees B_BOX at B_b, but neither W_a (behind the
      grey box) nor W_b (behind the trashbin): a distinct belief, W_BOX at W_a.
    events:
      - PATRICK returns
      # One more frame, nothing changing: Algorithm 2 computes an agent's facts before it checks
      # whether he sees the place where he believes an object is, so what he notices on his
      # return shows in his facts from the next frame on.
      - PATRICK waits

  - name: d_patrick_first_action
    description: >-
      Fig. 5(a). Patrick's first action, on the black box only: he puts it down at the table's
      edge in front of him (within his reach). W_b stays hidden from him.
    event:
      event: PATRICK moves B_BOX
      to: {on: TABLE, at: [-0.1, -0.3]}

  - name: e_patrick_looks_at_w_box
    description: >-
      Fig. 5(b). Patrick walks to the table's east end and looks at the white box's new place,
      next to the trashbin: he sees it.
    frame:
      agents:
        PATRICK:
          body: {position: [1.15, 0.3, 0.875], yaw_deg: 180}
          head: {position: [1.05, 0.3, 1.6], look_at: W_BOX}

# The paper's Fig. 5 and Fig. 6: skipping a communication action.
#
# The room of Fig. 1 (paper-fig1.yaml has the top view and every place's coordinates), with the
# robot at its original place (body (0.2, 1.35), out of reach of the table: it only speaks here)
# and the black box next to the grey box, at B_b (-0.15, -0.08), within Patrick's reach.
# (a) Everyone sees both boxes; then Bob puts the white box next to the pink trashbin, at W_b
#     (0.70, 0.31): from where Patrick stands the trashbin hides it, but he saw it go (present
#     agents notice every action).
# (b) Patrick is away; Bob moves the white box away from the trashbin, to W_a (-0.40, 0.26),
#     next to the grey box, which hides it from Patrick's place.
# (c) Fig. 5(a): Patrick comes back. He can see neither W_b (behind the trashbin) nor W_a (behind
#     the grey box): he thinks the white box is still close to the pink trashbin, a distinct
#     belief. The plan (Fig. 6(a)) has Patrick take the black box first, and the robot contradict
#     him just before his first action that involves the white box.
# (d) Fig. 5(b): after his first action (the demo plays this step once Patrick has thrown the
#     black box), Patrick steps to the table's west end and looks at the white box's new place:
#     he sees it there, his belief is the robot's, and the contradiction is skipped when its turn
#     comes: its effect already holds (Fig. 6(b)).
#
# Sight lines (checked by tests/geometry/scenario/test_loader.py):
#   - in (a) and (c) every line from Patrick's eyes (-0.2, -0.75, 1.6) to W_b goes through the
#     trashbin; in (c) every line to W_a through the grey box;
#   - in (d) his eyes are at (-1.05, 0.15, 1.6), west of the grey box and north of its far side
#     (y 0.13): nothing stands between them and W_a; his gaze goes through its centre;
#   - the robot sees both boxes at every step.
name: paper-fig5
description: >-
  Skipping communication: while Patrick is away, Bob moves the white box from next to the pink
  trashbin to behind the grey box; back, Patrick still thinks it is close to the trashbin, until,
  after his first action, he looks at its new place.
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
    pose: {on: TABLE, at: [-0.15, -0.08]}      # B_b: next to the grey box, within his reach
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
      Everyone sees both boxes; then Bob puts the white box next to the pink trashbin, where the
      trashbin hides it from Patrick, who saw it go.
    event:
      event: BOB moves W_BOX
      to: {on: TABLE, at: [0.7, 0.31]}         # W_b

  - name: b_patrick_away
    description: Patrick leaves; Bob moves the white box away from the trashbin, behind the grey box.
    events:
      - PATRICK leaves
      - event: BOB moves W_BOX
        to: {on: TABLE, at: [-0.4, 0.26]}      # W_a: behind the grey box from Patrick's place

  - name: c_patrick_back
    description: >-
      Fig. 5(a). Patrick is back where he stood: he sees neither W_b (behind the trashbin) nor W_a
      (behind the grey box): he still thinks the white box is close to the pink trashbin.
    events:
      - PATRICK returns
      # One more frame, nothing changing: Algorithm 2 computes an agent's facts before it checks
      # whether he sees the place where he believes an object is, so what he notices on his
      # return shows in his facts from the next frame on.
      - PATRICK waits

  - name: d_patrick_sees_w_box
    description: >-
      Fig. 5(b). After his first action, Patrick steps to the table's west end and looks at the
      white box's new place, behind the grey box: he sees it.
    frame:
      agents:
        PATRICK:
          body: {position: [-1.15, 0.15, 0.875], yaw_deg: 0}
          head: {position: [-1.05, 0.15, 1.6], look_at: W_BOX}

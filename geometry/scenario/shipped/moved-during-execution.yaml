# The world changing under the plan: Fig. 1's scene and story, then someone moves the white box
# while the plan is being executed.
#
# (a)-(c) as in paper-fig1.yaml (its header has the top view and every place's coordinates):
#     back from his absence, Patrick believes the white box is behind the grey box (W_a), the robot
#     sees it next to the pink trashbin (W_b); the robot reaches the black box (B_b), not W_b.
# (d) During the execution (the demo plays this step once Patrick has walked to the white box):
#     Bob takes the white box and puts it back behind the grey box, at W_a, where the robot
#     reaches it; Patrick, present, sees him do it (present agents notice every action). The plan
#     no longer fits: the executive replans from the current models.
name: moved-during-execution
description: >-
  Fig. 1's false belief, then, while the robot and Patrick clean the table, Bob moves the white
  box behind the grey box: the plan no longer fits the world, and a new one is made.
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
    fov_deg: 120
    reach_m: 0.85
    body: {position: [-0.25, 0.8, 0.65], yaw_deg: -90}
    head: {position: [0.0, 1.0, 1.2], look_at: [0.15, 0.0, 0.8]}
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
      Fig. 1(a). Everyone sees both boxes; then Bob puts the white box behind the grey box, where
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

  - name: d_bob_moves_w_box
    description: >-
      During the execution: Bob takes the white box from next to the trashbin and puts it behind
      the grey box, within the robot's reach, while everyone watches.
    event:
      event: BOB moves W_BOX
      to: {on: TABLE, at: [-0.4, 0.26]}        # W_a

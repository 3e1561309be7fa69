# The paper's Fig. 1: a false (distinct) belief.
#
# (a) Patrick, Bob and the robot share the same beliefs. Bob puts the white box behind the grey
#     box while Patrick watches: from where Patrick stands the grey box hides it, but he saw it
#     put there (present agents notice every action).
# (b) Patrick is away; Bob moves the two boxes: the white one next to the pink trashbin, the
#     black one next to the grey box.
# (c) Patrick comes back. He sees the black box's new place, but neither the white box's former
#     place (still behind the grey box from where he stands) nor its new one (behind the pink
#     trashbin from where he stands): he still believes it is next to the grey box.
# (d) Section VI-A: Patrick looks behind the grey box, where he believes the white box is: his
#     gaze goes through W_a's centre (which he cannot see) and 43 degrees away from W_b (the
#     paper has "W_BOX isLookedAtBy PATRICK" in Patrick's model, not in the robot's).
#
# Units: metres; x along the table, y across it, z up. Top view (not to scale):
#
#               ROBOT (-0.25, 0.8), a 0.6 m square base, facing -y; its camera at (0.0, 1.0, 1.2)
#
#   y=+0.4 +------------------------------------------------------------+
#          |           W_a                                       W_b    |
#          |  +------------------+                    +--------+        |
#          |  |     GREY_BOX     |                    | PINK_  |        |
#          |  |    0.5 m cube    | B_b                | TRASH- |        |
#          |  |                  |                    | BIN    |        |   BOB (1.25, -0.55)
#          |  |                  |              B_a   +--------+        |   eyes (1.15, -0.55, 1.6)
#          |  +------------------+     W_init                           |   facing -x
#   y=-0.4 +------------------------------------------------------------+
#        x=-0.8                   PATRICK (-0.2, -0.85)                x=+0.8
#                                 eyes (-0.2, -0.75, 1.6), facing +y
#
# The places (centres on the table's top; the small boxes are 0.12 m cubes, centre z 0.81):
#   TABLE           1.6 x 0.8 x 0.75, centred on the origin: top at z 0.75
#   GREY_BOX        0.5 m cube at (-0.52, -0.12): x -0.77..-0.27, y -0.37..0.13, top z 1.25
#   PINK_TRASHBIN   0.3 x 0.3 x 0.45 at (0.45, 0.12): x 0.30..0.60, y -0.03..0.27, top z 1.20
#   W_init (-0.00, -0.28)  the white box at the start, in plain view of everyone
#   W_a    (-0.40,  0.26)  right behind the grey box as seen from Patrick (7 cm gap): next to it
#   B_a    ( 0.22, -0.16)  next to the trashbin (7 cm gap), 0.43 m from the grey box
#   W_b    ( 0.70,  0.31)  right behind the trashbin as seen from Patrick: next to it
#   B_b    (-0.15, -0.08)  next to the grey box, on its east side (6 cm gap)
#
# Who sees what (every sight line below is checked by tests/geometry/scenario/test_loader.py with
# segments from the eyes to the 8 corners and the centre of each small box, with a 2 cm margin):
#   - at the start everyone sees both boxes (W_init, B_a);
#   - every line from Patrick's eyes (1.6 m high, 0.38 m from the grey box's near side) down to
#     W_a goes through the grey box (top at 1.25 m): Patrick cannot see W_a, in (a), (c), (d);
#   - every line from Patrick's eyes to W_b goes through the trashbin (top at 1.2 m): he cannot
#     see W_b in (c) and (d); both places are inside his field of view: they are hidden, not
#     out of sight;
#   - Patrick sees B_a and B_b: nothing stands between;
#   - the robot sees both boxes at every step (its camera at 1.2 m, 120 degrees wide, from the
#     north side: W_a is on its side of the grey box, W_b on its side of the trashbin); Bob sees
#     W_init, B_a, W_b and B_b in full and most of W_a (the grey box's corner hides two of its
#     corners).
#
# Who reaches what: a person 0.75 m from the body centre, the robot 0.85 m (``reach_m``); leaving
# at 0.10 m more. The robot reaches W_a and B_b, not W_b (1.0 m): in (c) it reaches the black
# box, not the white one, which is beyond Patrick's reach too (he has to walk to it); Patrick
# reaches B_b from where he stands.
name: paper-fig1
description: >-
  False belief: Patrick is away while Bob moves the white box from behind the grey box to next to
  the pink trashbin; back, he can see neither place and still believes it is next to the grey box.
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

  - name: d_patrick_looks_behind_grey_box
    description: >-
      Section VI-A. Patrick looks where he believes the white box is, behind the grey box; he
      still cannot see that place, nor W_b.
    event: PATRICK looks at [-0.4, 0.26, 0.81]

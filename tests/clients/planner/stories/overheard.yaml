# Fig. 1's scene (paper-fig1.yaml has the top view and every place), but both humans are away
# while the robot moves the white box from behind the grey box (W_a) to behind the trashbin
# (W_b); back, each stands where he sees neither place: both believe it is behind the grey box.
# Bob comes back next to Patrick, within hearing of the robot (5 m): he overhears what the
# robot tells Patrick in public.
name: overheard
description: Both humans believe the white box is behind the grey box; the robot tells Patrick.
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
    event:
      event: BOB moves W_BOX
      to: {on: TABLE, at: [-0.4, 0.26]}        # W_a
  - name: b_both_away
    events:
      - PATRICK leaves
      - BOB leaves
      - event: ROBOT moves W_BOX
        to: {on: TABLE, at: [0.7, 0.31]}       # W_b
  - name: c_both_back
    events:
      - PATRICK returns
      - event: BOB returns
        body: {position: [-0.7, -0.85, 0.875], yaw_deg: 90}
        head: {position: [-0.7, -0.75, 1.6], look_at: [0.2, 0.05, 0.8]}
      - PATRICK waits

# An open bin shows what is in it to whoever sees over its rim; a closed one hides it.
# Top view (x right, y up), the floor at z = 0:
#
#     BOB (5.0, 0)  eyes 1.6 m high, 4 m from the bin: his lines of sight meet its near wall
#     PATRICK (0.2, 0)  eyes 1.6 m high, 0.8 m from the bin: he sees over the rim
#     BIN (1.0, 0)  0.4 m, open; W_BOX (0.12 m) on its bottom
#     CHEST (1.0, 1.5)  0.4 m, closed
#     ROBOT (1.0, -1.6)  eyes 1.2 m high
name: open-bin
description: Patrick sees the box in the open bin; it is closed; the box moves while he is away.
time_step: 1.0

entities:
  - id: BIN
    class: Trashbin
    shape: {box: [0.4, 0.4, 0.4]}
    pose: [1.0, 0.0, 0.2]
    container: open
  - id: CHEST
    class: Container
    shape: {box: [0.4, 0.4, 0.4]}
    pose: [1.0, 1.5, 0.2]
    container: closed
  - id: W_BOX
    class: Box
    shape: {box: [0.12, 0.12, 0.12]}
    pose: [1.0, 0.0, 0.06]
    movable: true

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [1.0, -1.6, 0.65], yaw_deg: 90}
    head: {position: [1.0, -1.5, 1.2], look_at: BIN}
  - id: PATRICK
    class: Human
    body: {position: [0.2, 0.0, 0.875]}
    head: {position: [0.2, 0.0, 1.6], look_at: BIN}
  - id: BOB
    class: Human
    body: {position: [5.0, 0.0, 0.875], yaw_deg: 180}
    head: {position: [5.0, 0.0, 1.6], look_at: BIN}

steps:
  - name: start
  - name: patrick_closes_bin
    event: PATRICK closes BIN
  - name: bob_comes_closer
    frame:
      agents:
        BOB: {body: {position: [1.8, 0.0, 0.875]}, head: {position: [1.8, 0.0, 1.6], look_at: BIN}}
  - name: patrick_leaves
    event: PATRICK leaves
  - name: bob_opens_bin
    event: BOB opens BIN
  - name: bob_moves_box
    events:
      - BOB opens CHEST
      - event: BOB moves W_BOX
        to: [1.0, 1.5, 0.06]
      - BOB closes CHEST
      - BOB closes BIN
  - name: patrick_returns
    event: PATRICK returns
  - name: patrick_opens_bin
    events:
      - PATRICK opens BIN
      - PATRICK waits      # he sees it is not there: Algorithm 2 says so from the next frame
  - name: patrick_opens_chest
    events:
      - PATRICK opens CHEST
      - PATRICK looks at CHEST
  - name: patrick_goes_to_chest
    frame:
      agents:
        PATRICK:
          body: {position: [1.0, 0.9, 0.875]}
          head: {position: [1.0, 0.9, 1.6], look_at: CHEST}

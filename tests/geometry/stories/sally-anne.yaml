# Sally-Anne (Baron-Cohen, Leslie & Frith, 1985): first order, and second order in the chains.
# The basket and the box are open containers, too deep for anyone's eyes to reach the marble on
# their bottom: a marble inside one is hidden to everyone.
name: sally-anne
description: Sally puts the marble in the basket and leaves; Anne moves it to the box.
time_step: 1.0

entities:
  - id: TABLE
    class: Table
    shape: {box: [1.6, 0.8, 0.75]}
    pose: {position: [0.0, 0.0, 0.375]}
  - id: BASKET
    class: Container
    shape: {box: [0.3, 0.3, 0.3]}
    pose: {on: TABLE, at: [-0.5, 0.0]}
    container: open
  - id: BOX
    class: Box
    shape: {box: [0.3, 0.3, 0.3]}
    pose: {on: TABLE, at: [0.5, 0.0]}
    container: open
  - id: MARBLE
    class: PhysicalObject
    shape: {box: [0.06, 0.06, 0.06]}
    pose: {on: TABLE, at: [0.0, -0.3]}
    movable: true

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [1.6, 0.0, 0.65], yaw_deg: 180}
    head: {position: [1.5, 0.0, 1.2], look_at: [0.0, 0.0, 0.8]}
  - id: SALLY
    class: Human
    body: {position: [0.0, -1.0, 0.875], yaw_deg: 90}
    head: {position: [0.0, -0.9, 1.6], look_at: [0.0, 0.0, 0.8]}
  - id: ANNE
    class: Human
    body: {position: [0.0, 1.0, 0.875], yaw_deg: -90}
    head: {position: [0.0, 0.9, 1.6], look_at: [0.0, 0.0, 0.8]}

steps:
  - name: start
  - name: sally_puts
    event:
      event: SALLY moves MARBLE
      to: [-0.5, 0.0, 0.78]
  - name: sally_leaves
    event: SALLY leaves
  - name: anne_moves
    event:
      event: ANNE moves MARBLE
      to: [0.5, 0.0, 0.78]
  - name: sally_returns
    event: SALLY returns

# Perner & Wimmer (1985): the second-order false belief. The van is in the park; Mary goes
# home; the van goes to the church, John sees it go; John leaves; Mary comes back and sees the
# van at the church. Mary does not know that John knows.
name: ice-cream-van
description: Where does Mary think John will go for an ice cream?
time_step: 1.0

entities:
  - id: PARK
    class: Table
    shape: {box: [0.6, 0.6, 0.75]}
    pose: {position: [-1.5, 0.0, 0.375]}
  - id: CHURCH
    class: Table
    shape: {box: [0.6, 0.6, 0.75]}
    pose: {position: [1.5, 0.0, 0.375]}
  - id: VAN
    class: PhysicalObject
    shape: {box: [0.2, 0.2, 0.2]}
    pose: {on: PARK}
    movable: true

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [0.0, -2.5, 0.65], yaw_deg: 90}
    head: {position: [0.0, -2.4, 1.2], look_at: [0.0, 0.0, 0.8]}
  - id: MARY
    class: Human
    body: {position: [0.0, -1.2, 0.875], yaw_deg: 90}
    head: {position: [0.0, -1.1, 1.6], look_at: [0.0, 0.0, 0.8]}
  - id: JOHN
    class: Human
    body: {position: [0.0, 1.2, 0.875], yaw_deg: -90}
    head: {position: [0.0, 1.1, 1.6], look_at: [0.0, 0.0, 0.8]}

steps:
  - name: start
  - name: mary_leaves
    event: MARY leaves
  - name: van_moves
    event:
      event: ROBOT moves VAN
      to: {on: CHURCH}
  - name: john_leaves
    event: JOHN leaves
  - name: mary_returns
    event: MARY returns

# Three agents, a third-order belief: Bruno is away while the cup moves, and comes back looking
# away. Alice saw Clara see it move; she believes Bruno believes Clara still thinks it is where
# it was. Then Bruno turns and sees it.
name: three-agents
description: Where does Alice think Bruno thinks Clara thinks the cup is?
time_step: 1.0

entities:
  - id: TABLE_1
    class: Table
    shape: {box: [0.6, 0.6, 0.75]}
    pose: {position: [-1.0, 0.0, 0.375]}
  - id: TABLE_2
    class: Table
    shape: {box: [0.6, 0.6, 0.75]}
    pose: {position: [1.0, 0.0, 0.375]}
  - id: CUP
    class: PhysicalObject
    shape: {box: [0.1, 0.1, 0.1]}
    pose: {on: TABLE_1}
    movable: true

agents:
  - id: ROBOT
    class: Robot
    shape: {box: [0.6, 0.6, 1.3]}
    body: {position: [2.5, 0.0, 0.65], yaw_deg: 180}
    head: {position: [2.4, 0.0, 1.2], look_at: [0.0, 0.0, 0.8]}
  - id: ALICE
    class: Human
    body: {position: [0.0, -1.5, 0.875], yaw_deg: 90}
    head: {position: [0.0, -1.4, 1.6], look_at: [0.0, 0.0, 0.8]}
  - id: BRUNO
    class: Human
    body: {position: [-2.5, 0.0, 0.875], yaw_deg: 0}
    head: {position: [-2.4, 0.0, 1.6], look_at: [0.0, 0.0, 0.8]}
  - id: CLARA
    class: Human
    body: {position: [0.0, 1.5, 0.875], yaw_deg: -90}
    head: {position: [0.0, 1.4, 1.6], look_at: [0.0, 0.0, 0.8]}

steps:
  - name: start
  - name: bruno_leaves
    event: BRUNO leaves
  - name: cup_moves
    event:
      event: ROBOT moves CUP
      to: {on: TABLE_2}
  - name: bruno_returns
    event:
      event: BRUNO returns
      head: {position: [-2.4, 0.0, 1.6], look_at: [-5.0, 0.0, 1.6]}
  - name: bruno_looks
    event: BRUNO looks at TABLE_2

# The world changing under the plan: Fig. 4(a)'s plan, then Bob moves the white box while it runs.
# While Patrick walks to the white box and the robot picks the black one, Bob puts the white box
# behind the grey box (the scenario's step d): when the next step's turn comes, the executive sees
# that the white box is not where the plan had it, and replans from the current models, saying why.
scenario: moved-during-execution
story_until: c_patrick_back
figure: "Fig. 4(a), then replanned"
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]
moments:
  - after: "pick(ROBOT, B_BOX)"
    play: d_bob_moves_w_box

# The world changing under the plan: Fig. 4(a)'s plan, then Bob moves the white box while it runs.
# Once Patrick has walked to the white box (while the robot picks the black one, their streams
# running at the same time), Bob puts it behind the grey box (the scenario's step d): when
# Patrick's next step's turn comes, the executive sees that the white box is not where the plan
# had it, stops the robot's stream too and replans from the current models, saying why. How far
# the robot got with the black box by then is the threads' business: the new plan starts from it.
scenario: moved-during-execution
story_until: c_patrick_back
figure: "Fig. 4(a), then replanned"
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]
moments:
  - after: "go_to(PATRICK, W_BOX)"
    play: d_bob_moves_w_box

# The paper's Fig. 5 and Fig. 6: a communication skipped.
# The story of Fig. 1 up to Patrick's return (a false belief about the white box). The plan
# contradicts him only before his first action on the white box; after he has thrown the black
# box he walks to the trashbin's side and sees the white box there (the scenario's step e): when
# its turn comes, the contradiction's effect already holds, and it is skipped (Fig. 6(b)).
scenario: paper-fig5
story_until: c_patrick_back
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]
moments:
  - after: "throw(PATRICK, B_BOX, PINK_TRASHBIN)"
    play: e_patrick_looks_at_w_box

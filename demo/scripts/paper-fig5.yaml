# The paper's Fig. 5 and Fig. 6: a communication skipped.
# While Patrick is away, Bob moves the white box from next to the pink trashbin to behind the grey
# box; back, Patrick still thinks it is close to the trashbin (Fig. 5(a)). The robot reaches
# neither box: the plan (Fig. 6(a)) has Patrick take the black box, and the robot contradict him
# just before his first action that involves the white box. Once he has thrown the black box he
# steps to the table's west end and sees the white box there (the scenario's step d, Fig. 5(b)):
# when its turn comes, the contradiction's effect already holds, and it is skipped (Fig. 6(b)).
scenario: paper-fig5
story_until: c_patrick_back
figure: "Fig. 6(a); executed as Fig. 6(b)"
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]
moments:
  - after: "throw(PATRICK, B_BOX, PINK_TRASHBIN)"
    play: d_patrick_sees_w_box

# The paper's Fig. 1 and Fig. 4(a): a false belief.
# Patrick comes back and still believes the white box is behind the grey box; looking there, he
# is told proactively where it is. The plan for "clean the table" has the robot, which reaches
# the black box, take it, and Patrick the white one, told first where it is if he still
# believes it elsewhere.
scenario: paper-fig1
story_until: d_patrick_looks_behind_grey_box
questions:
  - {speaker: PATRICK, text: "Where is the box?"}
  - {speaker: PATRICK, text: "Where is the white box?"}
figure: "Fig. 4(a)"
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]

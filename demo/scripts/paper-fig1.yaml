# The paper's Fig. 1 and Fig. 4(a): a false belief.
# Patrick comes back and still believes the white box is behind the grey box; looking there, he
# is told proactively where it is; the plan for "clean the table" contradicts him before his
# first action on the white box.
scenario: paper-fig1
story_until: d_patrick_looks_behind_grey_box
questions:
  - {speaker: PATRICK, text: "Where is the box?"}
  - {speaker: PATRICK, text: "Where is the white box?"}
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]

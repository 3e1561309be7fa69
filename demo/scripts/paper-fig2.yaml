# The paper's Fig. 2 and Fig. 4(b): a lack of belief.
# Patrick comes back and knows he does not know where the black box is: "Where is the box?" means
# the black box for him; the plan informs him before his first action on it.
scenario: paper-fig2
questions:
  - {speaker: PATRICK, text: "Where is the box?"}
  - {speaker: PATRICK, text: "What is on the table?"}
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]

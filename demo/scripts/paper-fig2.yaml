# The paper's Fig. 2 and Fig. 4(b): a lack of belief.
# Patrick comes back and knows he does not know where the black box is: "Where is the box?" means
# the black box for him. The plan (Fig. 4(b)) opens with the robot informing him where it is;
# he walks to it and picks it up while the robot takes the white box.
scenario: paper-fig2
questions:
  - {speaker: PATRICK, text: "Where is the box?"}
  - {speaker: PATRICK, text: "What is on the table?"}
figure: "Fig. 4(b)"
task:
  goal: clean_the_table
  agents: [ROBOT, PATRICK]

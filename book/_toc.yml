format: jb-book
root: intro
parts:
  - caption: Springs (Sec. 2)
    numbered: true
    chapters:
      - file: springs
      - file: fourier
  - caption: Drivetrain co-design (Sec. 3)
    numbered: true
    chapters:
      - file: drivetrain
      - file: fixed_spring
      - file: adaptive_spring
      - file: convex
  - caption: Component design (Sec. 4)
    numbered: true
    chapters:
      - file: fem
      - file: component_design
  - caption: Experimental validation (Sec. 5)
    numbered: true
    chapters:
      - file: rig
  - caption: Your machine
    numbered: true
    chapters:
      - file: your_machine
  - caption: Reference
    chapters:
      - file: scorecard
      - file: api
      - file: exec_stats

format: jb-book
root: index
chapters:
  - file: chapters/ch01_introduction
  - file: chapters/ch02_background
  - file: chapters/ch03_np_identification
  - file: chapters/ch04_driveline_model
  - file: chapters/ch05_quantitative_feedback_design
  - file: chapters/ch06_idle_speed_parameter_space
  - file: chapters/ch07_simulation_driveline_npqft
  - file: chapters/ch08_experimental_setup
  - file: chapters/ch09_experimental_driveline_npqft
  - file: chapters/ch10_electronic_throttle_npqft
  - file: chapters/ch11_extensions
  - file: chapters/design_from_data
  - file: references

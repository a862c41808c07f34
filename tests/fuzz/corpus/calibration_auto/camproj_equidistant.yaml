image_width: 640
image_height: 480
camera_name: "fish \"eye\""
camera_matrix:
  rows: 3
  cols: 3
  data: [535.915733961632, 0.0, 342.28315473308373, 0.0, 535.915733961632, 235.57082909788173, 0.0, 0.0, 1.0]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0.1, -0.02, 0.003, -0.0004]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [500.0, 0.0, 0.0, 0.0, 0.0, 500.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]

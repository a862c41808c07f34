image_width: 640
image_height: 480
camera_name: ""
camera_matrix:
  rows: 3
  cols: 3
  data: [535.915733961632, 0.0, 342.28315473308373, 0.0, 535.915733961632, 235.57082909788173, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.2663726090966068, -0.03858889892230465, 0.0017831947042852964, -0.0002812210044111547, 0.23839153080878486]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [535.915733961632, 0.0, 342.28315473308373, 0.0, 0.0, 535.915733961632, 235.57082909788173, 0.0, 0.0, 0.0, 1.0, 0.0]

image_width: 640
image_height: 480
camera_name: "fimagye\Nb"
camera_matrix:
  rows: 3
  cols: 3
  data: [535.915733961632, 0.0, 34, 0., 535.733961632, 235.57082909788173, 0.0, 0.0, 1.0]
distion_model: ronal_0]

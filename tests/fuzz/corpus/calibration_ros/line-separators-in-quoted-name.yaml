image_width: 640
image_height: 480
camera_name: "ls\Lps\Pc1\x9b"
camera_matrix:
  rows: 3
  cols: 3
  data: [500.0, 0.0, 320.0, 0.0, 500.0, 240.0, 0.0, 0.0, 1.0]

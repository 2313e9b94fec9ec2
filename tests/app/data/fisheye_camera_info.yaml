image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [ 630.09955,    0.     ,  318.42168,
            0.     ,  630.35844,  237.89231,
            0.     ,    0.     ,    1.     ]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0.09, -0.17, 0.001, 0.002]
rectification_matrix:
  rows: 3
  cols: 3
  data: [ 1.,  0.,  0.,
          0.,  1.,  0.,
          0.,  0.,  1.]
projection_matrix:
  rows: 3
  cols: 4
  data: [ 639.22064,    0.     ,  317.03482,    0.     ,
            0.     ,  642.07025,  237.12484,    0.     ,
            0.     ,    0.     ,    1.     ,    0.     ]

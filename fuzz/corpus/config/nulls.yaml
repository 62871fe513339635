render:
  pt_light_position: [0.0, 1.0, 2.0]
scene:
  up: z

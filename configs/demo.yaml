# genzi demo: a lighter config than the reference's, so `genzi demo` finishes in about two minutes on two cores.
# Merged over configs/default.yaml; the demo's report lists every value changed here.
views:
  max_views: 6                 # reference 16
render:
  image_size: 320              # reference 512
  samples_per_pixel: 1         # genzi default 4
sdf:
  box_size: [3.0, 3.0, 2.4]    # genzi default [4, 4, 3]
  voxel_size: 0.03             # genzi default 0.02
generate:
  inpaints_per_view: [2, 1]    # reference [4, 2]
lift:
  steps: [80, 80, 80, 110]     # reference [400, 400, 400, 400]

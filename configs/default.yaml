# genzi defaults. Values marked "reference" mirror the GenZI reference code (Sketchfab config); the
# rest are genzi's own. Override any key with --config FILE or --set key=value (dotted keys).
seed: 1                        # reference

scene:
  unit: auto                   # m | cm | mm | in | auto
  up: auto                     # y | z | auto

views:
  num_candidates: 256          # reference data.num_viewpoints: Fibonacci-sphere directions
  max_views: 16                # reference data.max_views
  distance: 2.0                # reference data.view_distances (m)
  fov_deg: 60.0                # reference data.fov (vertical)
  patch_radius: 0.15           # reference data.patch_radius (m)
  use_at_normal: true          # reference data.use_at_normal: keep directions < normal_cone_deg from the patch normal
  normal_cone_deg: 135.0       # reference
  min_elevation_deg: 0.0       # reference: directions strictly between these elevations above the horizon
  max_elevation_deg: 30.0      # reference
  min_ratio: 0.4               # reference: visibility ratio a kept view must exceed
  require_point_visible: true # genzi: a kept view must also see the point itself (the reference ranks by the patch ratio only)
  min_views: 1                 # fail when fewer views than this see the point
  znear: 0.1                   # reference
  zfar: 20.0                   # reference

render:
  image_size: 512              # reference render.image_size
  samples_per_pixel: 4         # anti-aliasing (the reference renders 1 sample)
  bg_color: [0.5, 0.5, 0.5, 0.0]   # reference pyrender default (RGBA, alpha 0)
  ambient_light: [0.0, 0.0, 0.0]   # reference default
  dir_light_color: [1.0, 1.0, 1.0] # reference default; the light is a headlight along the view direction
  dir_light_intensity: 5.0         # reference default
  pt_light_color: [1.0, 1.0, 1.0]  # reference default
  pt_light_intensity: 5.0          # reference default
  pt_light_position: null          # world xyz (m), null = no point light
  no_lighting: false               # reference: flat, unlit base colour
  cull_faces: false                # reference: back faces are drawn unless true
  shadows: false                   # reference
  human_color: [0.5, 0.5, 0.5]     # plain material of the body in composites (reference grey)

sdf:
  box_size: [4.0, 4.0, 3.0]    # local box around the point (m), big enough for a person lying down
  voxel_size: 0.02             # m
  sign: rays                   # rays (per-piece ray-parity voting, see scene/inside_test.h) | none (unsigned distance)
  sign_reach: 1.0              # m: how far the inside vote looks along each axis

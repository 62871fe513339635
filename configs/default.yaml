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
  sign: rays                   # rays (per-piece ray vote, parity and winding, see scene/inside_test.h) | parity (the vote without winding) | none (unsigned distance)
  sign_reach: 1.0              # m: how far the inside vote looks along each axis

keypoints:
  score_thresh: 0.25           # reference pose2d.score_thresh: a fitting keypoint counts as detected at this score
  min_joints: 13               # reference pose2d.min_num_joints: a view is used when this many of the 17 are detected

pose2d:                        # real mode's 2D pose model (genzi generate --pose PATH)
  dataset_index: -1            # ViTPose+ expert (-1: the model's default, 0 = COCO); plain ViTPose ignores it
  onnx_input_width: 192        # top-down ONNX models: the graph's input size (OpenCV cannot read it from the file)
  onnx_input_height: 256
  simcc_score: min             # ONNX SimCC models: min of the x and y maxima (mmpose) or mean (rtmlib, DWPose ports)

lift:
  init: triangulated           # where a fit starts: triangulated (genzi: the torso triangulated across the views,
                               # see lift/fit_setup.h) | reference (halfway between the cameras and the point, spec §2.5)
  placement_axes: xz           # reference smplx.rotation_axes
  placement_angles: [90.0, -90.0]  # reference smplx.rotation_angles (Sketchfab; PROX-S uses [90, 90])
  num_pca_comps: 12            # reference smplx.num_pca_comps (hand PCA, kept at 0)
  steps: [400, 400, 400, 400]  # reference optim.steps: sub-stage lengths, both stages
  weight_decay: 0.01           # reference (PyTorch AdamW default), every parameter group
  view_count_tau: 3            # reference loss.inpaint_min_views
  joint2d_rho: 0.2             # reference loss.joint2d_rho (Geman-McClure, normalised coordinates)
  beta0_weight: 0.5            # reference loss.beta0_weight
  scene_intersect_thresh: -0.01  # reference (m; PROX-S uses 0)
  joint3d_rho: 1.0             # reference loss.joint3d_rho
  learn_view_weights: true     # false: every view weight fixed at 1 (the paper's "w/o VC" ablation)
  log_every: 50                # reference log_freq
  self_intersect:
    max_collisions: 8          # reference (torch-mesh-isect buffer per triangle)
    sigma: 0.001               # reference DistanceFieldPenetrationLoss sigma (m)
    linear_max: 1000.0         # reference
    filter_adjacent_parts: false  # genzi option: SMPLify-X's filter of pairs of the same or adjacent body parts
  lrs:                         # per sub-stage, reference optim.*_lrs (identical in both stages)
    transl: [0.01, 0.01, 0.01, 0.01]
    orient: [0.01, 0.01, 0.01, 0.01]
    pose: [0.01, 0.01, 0.01, 0.01]
    betas: [0.01, 0.01, 0.01, 0.01]
    view_logits: [0.0, 0.01, 0.01, 0.01]  # reference optim.is_lrs: view weights frozen in sub-stage 0
  weights:                     # 5 knots per term (spec §6.4, §6.6), reference Sketchfab values
    stage0:
      view_count: [1, 1, 1, 1, 1]
      joint2d_torso: [1, 1, 1, 1, 1]
      joint2d_limb: [1, 1, 1, 1, 1]
      pose_prior: [0, 0, 0, 1.0e-4, 1.0e-3]
      betas: [0, 0, 0, 1.0e-3, 0.2]
      scene_intersect: [1, 0.1, 0.01, 0.1, 1]
      scene_nocontact: [0, 0, 0, 5, 10]  # reference; its cost in accuracy: bench/README.md, "What the no-contact term costs"
      self_intersect: [0, 0, 0, 0, 0]
      angle: [0, 0, 0, 1, 1]
      floating: [0, 0, 0, 0, 0]
      joint3d: [0, 0, 0, 0, 0]
    stage1:
      view_count: [1, 1, 1, 1, 1]
      joint2d_torso: [1, 1, 1, 1, 1]
      joint2d_limb: [1, 1, 1, 1, 1]
      pose_prior: [0, 0, 0, 1.0e-4, 1.0e-3]
      betas: [0, 0, 0, 1.0e-3, 0.2]
      scene_intersect: [1, 0.1, 0.01, 0.1, 2]
      scene_nocontact: [0, 0, 0, 5, 10]  # reference; its cost in accuracy: bench/README.md, "What the no-contact term costs"
      self_intersect: [0, 0, 0, 1.0e-6, 1.0e-5]
      angle: [0, 0, 0, 1, 1]
      floating: [0, 0, 0, 0, 0]
      joint3d: [0, 0, 0, 0, 0]

generate:
  inpaints_per_view: [4, 2]    # reference vlm.inpaints_per_view: hypotheses per stage (stage 0, stage 1)
  keep_fraction: 0.5           # reference: the best int(0.5 N) stage-0 fits are refined (N = 1 keeps none)
  dilate_size: 11              # reference vlm.dilate_size[1]: ones kernel for the stage-1 prior masks (pixels)
  dilate_iterations: 8         # reference vlm.dilate_iterations[1]
  ranking: fit                 # without --clip: genzi's fallback (2D-fit error + physical plausibility); --clip ranks by CLIP score
  contact_thresh: 0.0          # reference eval: a vertex with SDF <= this counts as contact (m)

imagine:
  template:
    name: ""                   # force a template by name ("" = choose from the prompt)
    noise_sigma: 0.01          # keypoint jitter, of the image size
    dropout_fraction: 0.05     # of all keypoints
    outlier_view_fraction: 0.2 # inconsistent views (decoy pose, mirrored or shifted skeleton)
  diffusion:                   # real mode (genzi generate --sd DIR): reference-spec §4
    prompt_prefix: "a woman"   # reference scene yml prompt_prefix; the person word the dynamic mask follows
    prompt_suffix: "wearing a white shirt and blue pants, full body"  # reference prompt_suffix
    negative_prompt: ""        # reference neg_prompts[pid], put before the global negatives
    negative_prompts_file: ""  # reference vlm.neg_prompt_path: one negative prompt per line ("" = none)
    token_indices: []          # reference token_indices into the prompt's tokens ([] = the person word's tokens)
    steps: 50                  # reference num_inference_steps
    guidance: 7.5              # reference guidance_scale
    scheduler: dpm_solver_multistep  # or ddim
    dynamic_mask_start: 0      # reference vlm.dynamic_mask_starts[0]
    dynamic_mask_stop: 25      # reference vlm.dynamic_mask_stops[0]: the mask freezes after this step
    attn_average_steps: 3      # reference vlm.attn_average_steps
    attn_thresh_start: 0.7     # reference vlm.attn_thresh_start: quantile of the attention map
    attn_thresh_end: 0.7       # reference vlm.attn_thresh_end
    attention_side: 0          # side of the cross-attention maps read (0: image side / 32 = the reference's 16 at 512)

seed: 3
views:
  max_views: 8
render:
  bg_color: [1, 1, 1, 1]

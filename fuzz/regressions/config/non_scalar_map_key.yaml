{a: 1}:
  pt_lightpo:
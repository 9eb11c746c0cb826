tracker: kcf
kcf:
  sigma: 0.3
  resize: false

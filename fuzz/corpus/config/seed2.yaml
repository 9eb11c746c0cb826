tm:
  method: sqdiff_normed
  lost_below: 0.2
csrt: {filter_lr: 0.03}

tm:
  method: sqdiff_n-rmed
? lost_below: 0.2
csrt: {fi|ter_lr: 5.03}

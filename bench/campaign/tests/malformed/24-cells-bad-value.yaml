# expect: 6:87 tracker.dropout_probability: value 1.5 out of range: must be in [0, 1] (in sweep cell 'noise')
name: bad
campaign:
  cells:
    - {name: none}
    - {name: noise, set: {tracker.position_sigma_m: 0.1, tracker.dropout_probability: 1.5}}

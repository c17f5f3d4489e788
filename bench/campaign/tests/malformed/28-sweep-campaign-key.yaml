# expect: 4:11 campaign.sweep.campaign.trials: the campaign cannot be swept (methods, trials and seed are the same in every cell)
name: bad
campaign:
  sweep: {campaign.trials: [1, 2]}

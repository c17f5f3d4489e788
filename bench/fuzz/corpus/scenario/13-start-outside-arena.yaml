# expect: 3:8 start: point (-5, 0, 1.5) is outside the arena
name: bad
start: [-5, 0, 1.5]

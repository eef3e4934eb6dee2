# built-in environment B (README, Maps)
name: B
path: null

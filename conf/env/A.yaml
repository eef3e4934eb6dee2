# built-in environment A (README, Maps)
name: A
path: null

# built-in environment C (README, Maps)
name: C
path: null

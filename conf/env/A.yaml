# built-in environment A (README, Maps)
name: A
path: null
division: manual   # or auto: env.division=auto searches for the division

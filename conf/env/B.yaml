# built-in environment B (README, Maps)
name: B
path: null
division: manual   # or auto: env.division=auto searches for the division

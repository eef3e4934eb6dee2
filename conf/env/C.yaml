# built-in environment C (README, Maps)
name: C
path: null
division: manual   # or auto: env.division=auto searches for the division

time: [1, 2

size: [10, 10]

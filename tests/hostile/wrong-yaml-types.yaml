image: {width: [960]}
lights: many

"""The Boeing 747 (seed 003) fixed-wing flight stack: gain design, observers, lateral control
laws, guidance and modes. Pure: no plants, no MAVLink."""

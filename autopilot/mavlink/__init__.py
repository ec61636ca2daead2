"""MAVLink at the edge: transports, pymavlink's generated codec, one service per microservice."""

# a robot will be described here

# Copyright 2026 boom_planner maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The ROS glue between the core and the nodes / bag tools: the topic and QoS table
(:mod:`.topics`), message conversions (:mod:`.messages`), parameters from the core schema
(:mod:`.parameters`), a node's process (:mod:`.spin`) and child processes (:mod:`.processes`).

Layers, nothing pointing up: core (no rclpy) <- ``ros`` <- ``nodes``, ``bag``.
"""
